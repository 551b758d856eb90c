// The embedded shaders come out of one zlib stream (shaders/pack_spirv.cpp): every variant must
// inflate to whole SPIR-V — the magic number, and instructions whose word counts end exactly at
// the module's end (a wrong offset or length in the index would cut one mid-instruction).
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "runtime/shader_registry.h"
#include "runtime/vk_check.h"

namespace vge {
namespace {

TEST(ShaderRegistry, EveryEmbeddedShaderIsWholeSpirv) {
  const auto all = shaders::all();
  ASSERT_GT(all.size(), 100u);
  std::set<std::string> names;
  for (const auto& s : all) {
    EXPECT_TRUE(names.insert(s.name).second) << "two shaders named " << s.name;
    ASSERT_GT(s.words.size(), 5u) << s.name;
    EXPECT_EQ(s.words[0], 0x07230203u) << s.name;
    EXPECT_GT(s.words[3], 0u) << s.name << ": id bound";
    size_t at = 5, instructions = 0;
    while (at < s.words.size()) {
      const uint32_t count = s.words[at] >> 16;
      ASSERT_GT(count, 0u) << s.name << ": a zero-length instruction at word " << at;
      at += count;
      ++instructions;
    }
    EXPECT_EQ(at, s.words.size()) << s.name << ": the last instruction runs past the module";
    EXPECT_GT(instructions, 10u) << s.name;
    EXPECT_EQ(shaders::spirv(s.name).data(), s.words.data()) << s.name;
  }
  EXPECT_THROW(shaders::spirv("no_such_shader"), Error);
}

TEST(ShaderRegistry, ACorruptStreamIsAnErrorNotGarbage) {
  const unsigned char junk[] = {1, 2, 3, 4, 5, 6, 7, 8};
  const shaders::PackedShader index[] = {{"x", 0, 2}};
  EXPECT_THROW(shaders::unpack(junk, index, 2), Error);
}

}  // namespace
}  // namespace vge
