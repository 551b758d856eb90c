#pragma once
// SPIR-V of every shaders/*.comp variant, compiled by glslc at build time and
// embedded in the binary (cmake/EmbedShaders.cmake generates the table).
#include <cstdint>
#include <span>
#include <string_view>

namespace vge::shaders {

struct EmbeddedShader {
  const char* name;
  std::span<const uint32_t> words;
};

std::span<const EmbeddedShader> all();

// Throws vge::Error for an unknown name (a typo in an op, not a user error).
std::span<const uint32_t> spirv(std::string_view name);

}  // namespace vge::shaders
