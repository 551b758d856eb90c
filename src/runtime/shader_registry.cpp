#include "runtime/shader_registry.h"

#include <string>

#include "runtime/vk_check.h"

namespace vge::shaders {

std::span<const uint32_t> spirv(std::string_view name) {
  for (const auto& s : all())
    if (name == s.name) return s.words;
  throw Error("no embedded shader named '" + std::string(name) + "'");
}

}  // namespace vge::shaders
