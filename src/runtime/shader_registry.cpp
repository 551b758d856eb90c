#include "runtime/shader_registry.h"

#include <zlib.h>

#include <string>

#include "runtime/vk_check.h"

namespace vge::shaders {

std::vector<EmbeddedShader> unpack(std::span<const unsigned char> packed, std::span<const PackedShader> index,
                                   size_t words) {
  // Kept for the process (all() calls this once): the table's spans point into it.
  static std::vector<uint32_t> storage;
  std::vector<unsigned char> raw(words * 4);
  uLongf size = uLongf(raw.size());
  if (uncompress(raw.data(), &size, packed.data(), uLong(packed.size())) != Z_OK || size != raw.size())
    throw Error("the embedded shaders are corrupt (zlib inflate failed): rebuild the program");
  storage.resize(words);
  for (size_t i = 0; i < words; ++i)
    storage[i] = uint32_t(raw[4 * i]) | uint32_t(raw[4 * i + 1]) << 8 | uint32_t(raw[4 * i + 2]) << 16 |
                 uint32_t(raw[4 * i + 3]) << 24;
  std::vector<EmbeddedShader> table;
  for (const auto& s : index) table.push_back({s.name, std::span<const uint32_t>(storage.data() + s.offset, s.count)});
  return table;
}

std::span<const uint32_t> spirv(std::string_view name) {
  for (const auto& s : all())
    if (name == s.name) return s.words;
  throw Error("no embedded shader named '" + std::string(name) + "'");
}

}  // namespace vge::shaders
