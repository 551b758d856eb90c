// The llvmpipe vector width (runtime/llvmpipe_width.h), as a user's process gets it: the real
// program with LP_NATIVE_VECTOR_WIDTH unset or set, its `info --json` and the device's lanes.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "cli/reconstruct_test_util.h"
#include "runtime/llvmpipe_width.h"

namespace vge::test {
namespace {

struct Info {
  nlohmann::json width;
  nlohmann::json device;  // the selected one
};

Info info_with(const ScratchDir& dir, const std::string& env) {
  const CliRun r = run_cli(dir, "info --json", env);
  EXPECT_EQ(r.rc, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  return {j.at("llvmpipe_vector_width"), j.at("devices").at(j.at("selected").get<size_t>())};
}

bool is_llvmpipe(const nlohmann::json& device) {
  return device.at("name").get<std::string>().find("llvmpipe") != std::string::npos;
}

TEST(InfoCli, UnsetOnAnAvx512HostTheProgramRunsLlvmpipeAt512Bits) {
  ScratchDir dir;
  const Info info = info_with(dir, "env -u LP_NATIVE_VECTOR_WIDTH");
  if (!host_has_avx512()) {
    EXPECT_FALSE(info.width.at("set_by_vggt_edge").get<bool>());
    EXPECT_TRUE(info.width.at("value").is_null());
    GTEST_SKIP() << "this host has no AVX-512: the width stays Mesa's (checked)";
  }
  EXPECT_TRUE(info.width.at("set_by_vggt_edge").get<bool>()) << info.width.dump();
  EXPECT_EQ(info.width.at("value"), "512");
  if (is_llvmpipe(info.device)) {
    EXPECT_EQ(info.device.at("subgroup").at("size"), 16) << info.device.dump();
  }
}

TEST(InfoCli, AWidthTheUserSetIsKept) {
  ScratchDir dir;
  for (const char* value : {"256", "128"}) {
    const Info info = info_with(dir, std::string("LP_NATIVE_VECTOR_WIDTH=") + value);
    EXPECT_FALSE(info.width.at("set_by_vggt_edge").get<bool>());
    EXPECT_EQ(info.width.at("value"), value);
    EXPECT_NE(info.width.at("why").get<std::string>().find("(yours)"), std::string::npos);
    if (is_llvmpipe(info.device)) {
      EXPECT_EQ(info.device.at("subgroup").at("size"), std::stoi(value) / 32);
    }
  }
}

}  // namespace
}  // namespace vge::test
