#pragma once
// SPIR-V of every shaders/*.comp variant, compiled by glslc at build time and
// embedded in the binary (cmake/EmbedShaders.cmake generates the table): packed into one zlib
// stream by shaders/pack_spirv.cpp, inflated on the first call (~10 ms), or as plain words where
// the build cannot run its own tools (cross-compiling).
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace vge::shaders {

struct EmbeddedShader {
  const char* name;
  std::span<const uint32_t> words;
};

std::span<const EmbeddedShader> all();

// The packed form (generated source): a shader's place in the inflated words.
struct PackedShader {
  const char* name;
  size_t offset, count;  // in 32-bit words
};
// Inflates `packed` (zlib, little-endian words) into static storage and returns the table.
std::vector<EmbeddedShader> unpack(std::span<const unsigned char> packed, std::span<const PackedShader> index,
                                   size_t words);

// Throws vge::Error for an unknown name (a typo in an op, not a user error).
std::span<const uint32_t> spirv(std::string_view name);

}  // namespace vge::shaders
