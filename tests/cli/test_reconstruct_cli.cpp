// The program itself (the built vggt-edge, validation on): the --json summary, the
// messages a user sees for missing weights, an existing folder and a disk that fails
// mid-run, and the demo with and without weights.
#include <nlohmann/json.hpp>

#include "cli/reconstruct_test_util.h"

namespace vge::test {
namespace {

namespace fs = std::filesystem;

// No weights anywhere: VGGT_EDGE_WEIGHTS unset and an empty cache folder.
std::string no_weights_env(const ScratchDir& tmp) {
  return "env -u VGGT_EDGE_WEIGHTS " + own_cache_env(tmp);
}

void expect_validation_silent(const CliRun& r) {
  EXPECT_EQ(r.err.find("vulkan validation"), std::string::npos) << r.err;
}

TEST(ReconstructCli, JsonSummaryOnStdout) {
  ScratchDir tmp;
  const auto r = run_cli(tmp, "reconstruct '" + kFrames.string() + "' " + tiny_args() + " --frames 2 --out '" +
                                  (tmp / "out").string() + "' --json");
  ASSERT_EQ(r.rc, 0) << r.err;
  expect_validation_silent(r);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"], 2);
  EXPECT_EQ(j["of"], 4);
  EXPECT_GT(j["points"].get<int>(), 0);
  EXPECT_GT(j["timings_s"]["inference"].get<double>(), 0);
  EXPECT_TRUE(j["memory"].contains("peak_device_bytes"));
  EXPECT_TRUE(fs::exists(tmp / "out" / "report.json"));
  // With weights, frames are chosen on the checkpoint's own DINOv2; --embedding weightfree opts out.
  std::ifstream sel(tmp / "out" / "selection.json");
  const auto selection = nlohmann::json::parse(sel);
  EXPECT_NE(selection.dump().find("dino"), std::string::npos) << selection.dump();
  const auto wf = run_cli(tmp, "reconstruct '" + kFrames.string() + "' " + tiny_args() + " --frames 2 --embedding weightfree --out '" +
                                   (tmp / "out_wf").string() + "' --json");
  ASSERT_EQ(wf.rc, 0) << wf.err;
  std::ifstream sel_wf(tmp / "out_wf" / "selection.json");
  EXPECT_NE(nlohmann::json::parse(sel_wf).dump().find("weightfree"), std::string::npos);
  // uniform and random never use the embedding: no DINOv2 pass for them, even with weights.
  const auto uni = run_cli(tmp, "reconstruct '" + kFrames.string() + "' " + tiny_args() + " --frames 2 --select uniform --out '" +
                                    (tmp / "out_uni").string() + "' --json");
  ASSERT_EQ(uni.rc, 0) << uni.err;
  std::ifstream sel_uni(tmp / "out_uni" / "selection.json");
  const auto selection_uni = nlohmann::json::parse(sel_uni);
  EXPECT_EQ(selection_uni["embedding"].get<std::string>().rfind("weightfree", 0), 0u) << selection_uni.dump();
  EXPECT_EQ(selection_uni["strategy"], "uniform");
}

// A first run on a device says it is compiling (lavapipe compiles each new pipeline for seconds at
// first use) and counts those pipelines in report.json; the next run finds them in the log.
TEST(ReconstructCli, FirstRunCountsTheShadersItCompiles) {
  ScratchDir tmp;
  const std::string env = own_cache_env(tmp);
  auto run_once = [&](const std::string& out) {
    const auto r = run_cli(tmp, "reconstruct '" + kFrames.string() + "' " + tiny_args() +
                                    " --frames 2 --embedding weightfree -q --out '" + (tmp / out).string() + "'", env);
    EXPECT_EQ(r.rc, 0) << r.err;
    std::ifstream in(tmp / out / "report.json");
    return nlohmann::json::parse(in)["shaders"];
  };
  const auto first = run_once("a"), second = run_once("b");
  EXPECT_GT(first["new_on_this_machine"].get<int>(), 0) << first.dump();
  EXPECT_EQ(first["known"], 0);
  EXPECT_EQ(second["new_on_this_machine"], 0) << second.dump();
  EXPECT_EQ(second["known"], first["new_on_this_machine"]);
  EXPECT_EQ(first["log"].get<std::string>().rfind((tmp / "cache" / "vggt-edge").string(), 0), 0u) << first.dump();
}

TEST(ReconstructCli, NoWeightsSaysHowToGetThem) {
  ScratchDir tmp;
  const auto r = run_cli(tmp, "reconstruct '" + kFrames.string() + "' --out '" + (tmp / "out").string() + "'",
                         no_weights_env(tmp));
  EXPECT_EQ(r.rc, 1);
  for (const char* part : {"error: no VGGT weights", "facebook/VGGT-1B", "model.safetensors", "CC BY-NC 4.0",
                           "check the model card", "VGGT_EDGE_WEIGHTS", "vggt-edge quantize"})
    EXPECT_NE(r.err.find(part), std::string::npos) << part << " not in: " << r.err;
  EXPECT_FALSE(fs::exists(tmp / "out"));
}

TEST(ReconstructCli, ExistingOutputIsRefused) {
  ScratchDir tmp;
  fs::create_directories(tmp / "out");
  const auto r = run_cli(tmp, "reconstruct '" + kFrames.string() + "' " + tiny_args() + " --out '" + (tmp / "out").string() + "'");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("already exists (pass --overwrite to replace it)"), std::string::npos) << r.err;
}

// ulimit -f: every write past 16 KiB fails (EFBIG) — the disk "fills" in the middle of
// the exports. The run must fail with the file named and leave no folder behind.
TEST(ReconstructCli, FailingDiskWriteLeavesNoOutput) {
  ScratchDir tmp;
  const auto r = run_cli(tmp, "reconstruct '" + kFrames.string() + "' " + tiny_args() + " --frames 3 --out '" +
                                  (tmp / "out").string() + "'", "ulimit -f 16;");
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_NE(r.err.find("error: " + (tmp / "out" / "points.ply").string() + ": write failed: File too large"),
            std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no output folder was left"), std::string::npos) << r.err;
  for (const auto& e : fs::directory_iterator(tmp / ""))
    EXPECT_TRUE(e.path().filename() == "stdout.txt" || e.path().filename() == "stderr.txt") << "left behind: " << e.path();
}

TEST(ReconstructCli, HelpNamesTheDefaultHeads) {
  ScratchDir tmp;
  const auto r = run_cli(tmp, "reconstruct --help");
  EXPECT_EQ(r.rc, 0);
  EXPECT_NE(r.out.find("camera,depth,point (the default), track (adds tracks.csv)"), std::string::npos) << r.out;
}

TEST(DemoCli, WithoutWeightsSelectsScoresAndSaysWhereOutputsAre) {
  ScratchDir tmp;
  const auto r = run_cli(tmp, "demo --out '" + (tmp / "demo").string() + "'", no_weights_env(tmp));
  ASSERT_EQ(r.rc, 0) << r.err;
  expect_validation_silent(r);
  for (const char* s : {"uniform", "random", "kmeans", "kcenter"}) {
    EXPECT_TRUE(fs::exists(tmp / "demo" / "selection" / (std::string(s) + ".png"))) << s;
    EXPECT_NE(r.out.find(std::string("  ") + s), std::string::npos) << r.out;
  }
  for (const char* f : {"coverage/coverage.csv", "coverage/results.csv", "coverage/coverage_radius.png",
                        "coverage/coverage_mean.png", "demo.json"})
    EXPECT_TRUE(fs::exists(tmp / "demo" / f)) << f;
  EXPECT_FALSE(fs::exists(tmp / "demo" / "reconstruction"));
  EXPECT_NE(r.out.find("reconstruction skipped (no weights)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("facebook/VGGT-1B"), std::string::npos);
  EXPECT_NE(r.out.find("outputs in " + (tmp / "demo").string()), std::string::npos) << r.out;
  // Runs again into its own folder only when asked.
  const auto again = run_cli(tmp, "demo --out '" + (tmp / "demo").string() + "'", no_weights_env(tmp));
  EXPECT_EQ(again.rc, 1);
  EXPECT_NE(again.err.find("already exists (pass --overwrite to replace it)"), std::string::npos) << again.err;
  EXPECT_EQ(run_cli(tmp, "demo --overwrite --out '" + (tmp / "demo").string() + "'", no_weights_env(tmp)).rc, 0);
}

TEST(DemoCli, WithWeightsReconstructsAndEvaluates) {
  ScratchDir tmp;
  const auto r = run_cli(tmp, "demo --out '" + (tmp / "demo").string() + "' " + tiny_args() + " --frames 4");
  ASSERT_EQ(r.rc, 0) << r.err;
  expect_validation_silent(r);
  for (const char* f : {"points.ply", "colmap/images.txt", "trajectory.tum", "eval.json", "trajectory_plot.png", "report.json"})
    EXPECT_TRUE(fs::exists(tmp / "demo" / "reconstruction" / f)) << f;
  EXPECT_NE(r.out.find("ATE (Sim(3)) RMSE"), std::string::npos) << r.out;
}

TEST(DemoCli, NeverReplacesAFolderThatIsNotADemo) {
  ScratchDir tmp;
  fs::create_directories(tmp / "mine");
  write_bytes(tmp / "mine" / "keep.txt", "x");
  const auto r = run_cli(tmp, "demo --overwrite --out '" + (tmp / "mine").string() + "'", no_weights_env(tmp));
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("refusing to replace"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(tmp / "mine" / "keep.txt"));
}

// With VGGT_EDGE_VALIDATE=1 any validation message fails the run (exit 1, one stderr line),
// even from a command that does not check itself. The layer's best-practices checks (enabled
// through its VK_LAYER_ENABLES variable) report warnings on every run: a reliable trigger.
TEST(ValidationCli, AnyValidationMessageMakesTheRunFail) {
  ScratchDir tmp;
  const auto r = run_cli(tmp, "bench kcenter --n 64 --dim 8 --k 3",
                         "VGGT_EDGE_VALIDATE=1 VK_LAYER_ENABLES=VK_VALIDATION_FEATURE_ENABLE_BEST_PRACTICES_EXT");
  if (r.err.find("vulkan validation") == std::string::npos)
    GTEST_SKIP() << "this validation layer reports nothing with best practices on:\n" << r.err;
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_NE(r.err.find("vggt-edge: error: the Vulkan validation layer reported"), std::string::npos) << r.err;
  // Without the extra checks the same run is clean and succeeds.
  const auto clean = run_cli(tmp, "bench kcenter --n 64 --dim 8 --k 3", "VGGT_EDGE_VALIDATE=1");
  EXPECT_EQ(clean.rc, 0) << clean.err;
  expect_validation_silent(clean);
}

}  // namespace
}  // namespace vge::test

namespace vge::test {
namespace {

// The benches' CPU reference is OpenBLAS opened at run time (cli/bench_reference.h): with it a
// bench prints the ratio against it; without it (VGGT_EDGE_OPENBLAS naming no library, as on a
// machine without OpenBLAS) the kernel's answer is still checked, nothing is timed, and the
// output says why instead of comparing with a slower reference.
TEST(BenchCli, TheCpuReferenceIsOpenBlasOrNoneNeverASlowerOne) {
  ScratchDir tmp;
  const std::string gemm = "bench gemm --m 37 --n 29 --k 51 --repeat 1 --json";
  const auto with = run_cli(tmp, gemm);
  ASSERT_EQ(with.rc, 0) << with.err;
  const auto j = nlohmann::json::parse(with.out);
  if (j["reference"].get<std::string>().rfind("openblas sgemm (OpenBLAS ", 0) == 0) {
    EXPECT_GT(j["reference_gflops"].get<double>(), 0);
    EXPECT_GT(j["ratio"].get<double>(), 0);
  } else {
    ADD_FAILURE() << "this machine's OpenBLAS was not found (the build installs libopenblas0): " << j["reference"];
  }
  EXPECT_LT(j["max_rel_err"].get<double>(), 1e-5);

  const std::string none = "VGGT_EDGE_OPENBLAS=" + (tmp / "no-libopenblas.so").string();
  const auto without = run_cli(tmp, gemm, none);
  ASSERT_EQ(without.rc, 0) << without.err;
  const auto k = nlohmann::json::parse(without.out);
  EXPECT_EQ(k["reference"].get<std::string>().rfind("none: OpenBLAS not found (tried " + (tmp / "no-libopenblas.so").string(), 0), 0u)
      << k["reference"];
  EXPECT_TRUE(k["reference_gflops"].is_null());
  EXPECT_TRUE(k["ratio"].is_null());
  EXPECT_LT(k["max_rel_err"].get<double>(), 1e-5);  // still checked, against Eigen

  for (const std::string bench : {"bench attention --tokens 19 --heads 2 --dim 8 --repeat 1",
                                  "bench conv --frames 1 --h 9 --w 7 --c 5 --oc 6 --repeat 1"}) {
    const auto text = run_cli(tmp, bench, none);
    ASSERT_EQ(text.rc, 0) << bench << "\n" << text.err;
    EXPECT_NE(text.out.find("cpu ref: not timed: OpenBLAS not found"), std::string::npos) << text.out;
    EXPECT_EQ(text.out.find("ratio"), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("max rel err"), std::string::npos) << text.out;
  }
}

}  // namespace
}  // namespace vge::test

namespace vge::test {
namespace {

// `select` with the DINO embedding names the pipelines its first run compiles (minutes on
// lavapipe for VGGT-1B) and records them, so a second run on this machine reports none; the
// weight-free embedding runs no shaders and reports null.
TEST(SelectCli, DinoSelectionCountsTheShadersItsFirstRunCompiles) {
  ScratchDir tmp;
  const std::string env = own_cache_env(tmp);
  const std::string dino = "select '" + kFrames.string() + "' --frames 3 --embed-res 56 --json " + tiny_model_args();
  const auto first = run_cli(tmp, dino, env);
  ASSERT_EQ(first.rc, 0) << first.err;
  const auto a = nlohmann::json::parse(first.out)["shaders"];
  EXPECT_GT(a["new_on_this_machine"].get<int>(), 0) << a;
  const auto second = run_cli(tmp, dino, env);
  ASSERT_EQ(second.rc, 0) << second.err;
  const auto b = nlohmann::json::parse(second.out)["shaders"];
  EXPECT_EQ(b["new_on_this_machine"].get<int>(), 0) << b;
  EXPECT_EQ(b["known"].get<int>(), a["new_on_this_machine"].get<int>()) << b;
  const auto weightfree = run_cli(tmp, "select '" + kFrames.string() + "' --frames 3 --json", env);
  ASSERT_EQ(weightfree.rc, 0) << weightfree.err;
  EXPECT_TRUE(nlohmann::json::parse(weightfree.out)["shaders"].is_null());
}

}  // namespace
}  // namespace vge::test

namespace vge::test {
namespace {

// `bench model` says when its timed forward compiled shaders (a cold figure), and a second run on
// the same machine compiles none; a memory-only run executes nothing and vouches for nothing.
TEST(BenchCli, ModelSaysWhenItsTimedForwardCompiledShaders) {
  ScratchDir tmp;
  const std::string env = own_cache_env(tmp);
  const std::string model = "bench model " + tiny_model_args() + " --frames 1 --size 56x42";
  const auto dry = run_cli(tmp, model + " --memory-only --json", env);
  ASSERT_EQ(dry.rc, 0) << dry.err;
  const auto cold = run_cli(tmp, model, env);
  ASSERT_EQ(cold.rc, 0) << cold.err;
  EXPECT_NE(cold.out.find("first run on this machine:"), std::string::npos) << cold.out;
  const auto warm = run_cli(tmp, model + " --json", env);
  ASSERT_EQ(warm.rc, 0) << warm.err;
  const auto j = nlohmann::json::parse(warm.out)["shaders"];
  EXPECT_EQ(j["new_on_this_machine"].get<int>(), 0) << j;
  EXPECT_GT(j["known"].get<int>(), 0) << j;
}

}  // namespace
}  // namespace vge::test
