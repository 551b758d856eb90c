// `vggt-edge warmup` (pipeline/warmup.h): it compiles what a real run later uses — a reconstruct
// at another image size right after it meets no shader this machine has not run — and a second
// warmup finds nothing new. The checkpoint of zeros it runs on is the scheme's exact layout.
#include <nlohmann/json.hpp>

#include "cli/reconstruct_test_util.h"
#include "model/config.h"
#include "model/shapes_only_checkpoint.h"
#include "pipeline/warmup.h"

namespace vge::test {
namespace {

namespace fs = std::filesystem;

TEST(WarmupCli, AReconstructAfterItCompilesNothingNew) {
  ScratchDir tmp;
  // A fresh log of compiled kernels (pipeline/first_run_shaders.h): this test's own machine.
  const std::string env = own_cache_env(tmp);
  const std::string config = "--config '" + (kTinyDir / "config.json").string() + "'";
  const auto first = run_cli(tmp, "warmup " + config + " --schemes fp32 --json", env);
  ASSERT_EQ(first.rc, 0) << first.err;
  const auto j = nlohmann::json::parse(first.out);
  EXPECT_GT(j["new_shaders"].get<int>(), 5) << j.dump();
  EXPECT_EQ(j["known_shaders"], 0);
  ASSERT_EQ(j["steps"].size(), 2u) << j.dump();
  EXPECT_EQ(j["steps"][0]["step"], "fp32");
  EXPECT_EQ(j["steps"][1]["step"], "kcenter");
  EXPECT_GT(j["steps"][1]["new_shaders"].get<int>(), 0) << "the selection kernels";

  const auto again = run_cli(tmp, "warmup " + config + " --schemes fp32 --json", env);
  ASSERT_EQ(again.rc, 0) << again.err;
  EXPECT_EQ(nlohmann::json::parse(again.out)["new_shaders"], 0) << again.out;

  // 112×84 frames, not warmup's 56×56: the pipelines do not depend on the image size.
  const auto r = run_cli(tmp, "reconstruct '" + kFrames.string() + "' --weights '" + (kTinyDir / "weights.safetensors").string() +
                                  "' " + config + " --target-size 112 --frames 2 --embedding weightfree -q --out '" +
                                  (tmp / "out").string() + "'", env);
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto shaders = nlohmann::json::parse(std::ifstream(tmp / "out" / "report.json"))["shaders"];
  EXPECT_EQ(shaders["new_on_this_machine"], 0) << shaders.dump();
  EXPECT_GT(shaders["known"].get<int>(), 0) << shaders.dump();
}

TEST(WarmupCli, SaysWhatItDidAndRefusesAnUnknownFormat) {
  ScratchDir tmp;
  const std::string env = own_cache_env(tmp);
  const std::string config = "--config '" + (kTinyDir / "config.json").string() + "'";
  const auto r = run_cli(tmp, "warmup " + config + " --schemes int8,int4", env);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("warmup: compiled "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(int8, int4)"), std::string::npos) << r.out;
  EXPECT_EQ(r.err.find("vulkan validation"), std::string::npos) << r.err;
  const auto again = run_cli(tmp, "warmup " + config + " --schemes int4", env);
  EXPECT_NE(again.out.find("was already compiled"), std::string::npos) << again.out;
  const auto quiet = run_cli(tmp, "warmup " + config + " --schemes int4 -q", env);
  EXPECT_EQ(quiet.rc, 0);
  EXPECT_EQ(quiet.out, "");
  const auto bad = run_cli(tmp, "warmup --schemes int3", env);
  EXPECT_EQ(bad.rc, 2);
  EXPECT_NE(bad.err.find("'int3' is not a weight format"), std::string::npos) << bad.err;
}

// VGGT-1B's track head pools its 64 px feature maps 6 times (7 correlation levels, down_ratio 2):
// 128 px at least, whole patches: 140. Without it the smallest frames do.
TEST(Warmup, FramesAreLargeEnoughForTheTrackHead) {
  model::VggtConfig cfg = model::vggt_1b_config();
  EXPECT_EQ(pipeline::warmup_image_size(cfg), 140);
  cfg.enable_track = false;
  EXPECT_EQ(pipeline::warmup_image_size(cfg), 56);
}

// Same tensors, dtypes and byte layout as the shapes-only checkpoint of the scheme, every byte zero.
TEST(ZeroCheckpoint, IsTheSchemesLayoutFilledWithZeros) {
  const model::VggtConfig cfg = model::load_config(kTinyDir / "config.json");
  for (const char* scheme : {"fp32", "fp16", "f16", "int8", "int8g", "int4"}) {
    const auto shapes = model::shapes_only_checkpoint(cfg, scheme);
    const auto zeros = model::zero_checkpoint(cfg, scheme);
    ASSERT_TRUE(zeros->has_data()) << scheme;
    EXPECT_FALSE(shapes->has_data()) << scheme;
    EXPECT_EQ(zeros->names(), shapes->names()) << scheme;
    EXPECT_EQ(zeros->data_section_bytes(), shapes->data_section_bytes()) << scheme;
    for (const auto& name : zeros->names()) {
      EXPECT_EQ(zeros->info(name).dtype_name, shapes->info(name).dtype_name) << scheme << " " << name;
      const auto bytes = zeros->data(name);
      EXPECT_TRUE(std::all_of(bytes.begin(), bytes.end(), [](std::byte b) { return b == std::byte{0}; }))
          << scheme << " " << name;
    }
  }
}

}  // namespace
}  // namespace vge::test
