// `vggt-edge sweep --weights` end to end on the shipped TUM sample with the tiny fixture
// model (random weights: the ATE values mean nothing, but they are deterministic), the
// validation layer on: every strategy x size gets an ATE, the same one on every run, the
// plot is written; and the inputs that cannot give an ATE fail with one clear error.
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/reconstruct_test_util.h"

namespace vge::test {
namespace {

namespace fs = std::filesystem;

const std::string kSample = "'" + kDemoData.string() + "'";

std::string tiny_model_args() {
  return "--config '" + (kTinyDir / "config.json").string() + "' --target-size 56 --embed-res 56";
}
std::string tiny_weights_flag() { return "--weights '" + (kTinyDir / "weights.safetensors").string() + "'"; }

void expect_validation_silent(const CliRun& r) {
  EXPECT_EQ(r.err.find("vulkan validation"), std::string::npos) << r.err;
}

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  size_t column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return size_t(it - header.begin());
  }
};

Csv read_csv(const fs::path& file) {
  Csv csv;
  std::istringstream in(slurp(file));
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream l(line);
    while (std::getline(l, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.push_back("");
    if (csv.header.empty()) csv.header = cells;
    else csv.rows.push_back(cells);
  }
  return csv;
}

TEST(SweepWeightsCli, AteForEveryStrategyAndSizeSameOnEveryRun) {
  ScratchDir tmp;
  const std::string sweep = "sweep " + kSample + " --strategies uniform,random,kmeans,kcenter --sizes 3,5 --seeds 2 ";
  const auto a = run_cli(tmp, sweep + tiny_weights_flag() + " " + tiny_model_args() + " --out '" +
                                  (tmp / "a").string() + "' --json");
  ASSERT_EQ(a.rc, 0) << a.err;
  expect_validation_silent(a);
  // The second run finds the weights through the environment, as reconstruct does.
  const auto b = run_cli(tmp, sweep + tiny_model_args() + " --out '" + (tmp / "b").string() + "'",
                         "VGGT_EDGE_WEIGHTS='" + (kTinyDir / "weights.safetensors").string() + "'");
  ASSERT_EQ(b.rc, 0) << b.err;
  expect_validation_silent(b);
  EXPECT_NE(b.out.find("ATE RMSE"), std::string::npos) << b.out;

  const Csv csv = read_csv(tmp / "a" / "results.csv");
  ASSERT_EQ(csv.rows.size(), 8u);  // 4 strategies x 2 sizes
  const size_t runs = csv.column("runs"), ate_runs = csv.column("ate_runs"), ate = csv.column("ate_rmse_mean"),
               ate_std = csv.column("ate_rmse_std"), rpe = csv.column("rpe_trans_rmse_mean");
  csv.column("pose_radius_mean");  // the coverage columns stay
  for (const auto& row : csv.rows) {
    ASSERT_EQ(row.size(), csv.header.size());
    EXPECT_EQ(row[ate_runs], row[runs]) << row[1] << " " << row[2];
    for (size_t c : {ate, ate_std, rpe}) {
      const double v = std::stod(row[c]);
      EXPECT_TRUE(std::isfinite(v) && v >= 0) << csv.header[c] << " = " << row[c];
    }
  }
  EXPECT_EQ(slurp(tmp / "a" / "results.csv"), slurp(tmp / "b" / "results.csv"));  // deterministic
  for (const char* png : {"ate_vs_frames.png", "coverage_radius.png", "coverage_mean.png"})
    EXPECT_GT(fs::file_size(tmp / "a" / png), 1000u) << png;

  const auto j = nlohmann::json::parse(a.out);
  EXPECT_EQ(j["pool"], 16);  // one of the 17 frames is outside the ground truth
  ASSERT_EQ(j["cells"].size(), 8u);
  EXPECT_GT(j["cells"][0]["ate"]["rmse"]["mean"].get<double>(), 0);
  // One model run per distinct subset: uniform and kcenter repeat theirs for each seed.
  EXPECT_LE(j["model"]["runs"].get<int>(), 12);
  EXPECT_GE(j["model"]["runs"].get<int>(), 4);
  EXPECT_EQ(j["model"]["found_by"], "--weights");
  // kmeans / kcenter embed with the checkpoint's DINOv2, as reconstruct selects.
  EXPECT_EQ(j["embedding"], "dinov2-vggt-cls-56");
}

// --embedding weightfree: the subsets of the weight-free sweep, now with their ATE.
TEST(SweepWeightsCli, WeightFreeEmbeddingGivesTheWeightFreeSweepsSubsets) {
  ScratchDir tmp;
  const std::string sweep = "sweep " + kSample + " --strategies kcenter --sizes 3,5 --seeds 1 ";
  const auto plain = run_cli(tmp, sweep + "--out '" + (tmp / "plain").string() + "' --json", "env -u VGGT_EDGE_WEIGHTS");
  ASSERT_EQ(plain.rc, 0) << plain.err;
  const auto scored = run_cli(tmp, sweep + tiny_weights_flag() + " " + tiny_model_args() +
                                       " --embedding weightfree --out '" + (tmp / "scored").string() + "' --json");
  ASSERT_EQ(scored.rc, 0) << scored.err;
  expect_validation_silent(scored);
  const auto p = nlohmann::json::parse(plain.out), s = nlohmann::json::parse(scored.out);
  EXPECT_EQ(p["embedding"], s["embedding"]);
  ASSERT_EQ(s["cells"].size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(p["cells"][i]["coverage"], s["cells"][i]["coverage"]);  // same subsets
    EXPECT_FALSE(p["cells"][i].contains("ate"));
    EXPECT_TRUE(s["cells"][i]["ate"].is_object());
  }
  const auto r = run_cli(tmp, sweep + "--embedding dino --out '" + (tmp / "o").string() + "'", "env -u VGGT_EDGE_WEIGHTS");
  EXPECT_EQ(r.rc, 2);  // a usage error
  EXPECT_NE(r.err.find("--embedding dino: the DINOv2 embedding comes from the VGGT checkpoint"), std::string::npos)
      << r.err;
}

// Sizes the pool cannot give are skipped as in the weight-free sweep; a size too small to
// align (Sim(3) needs 3 cameras) keeps its coverage and says why it has no ATE.
TEST(SweepWeightsCli, TooLargeSkippedTooSmallWithoutAte) {
  ScratchDir tmp;
  const auto r = run_cli(tmp, "sweep " + kSample + " --strategies uniform --sizes 2,3,40 " + tiny_weights_flag() + " " +
                                  tiny_model_args() + " --out '" + (tmp / "o").string() + "'");
  ASSERT_EQ(r.rc, 0) << r.err;
  expect_validation_silent(r);
  EXPECT_NE(r.out.find("size 40 skipped: more than the 16 frames with ground truth"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("warning: size 2: no ATE"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("at least 3"), std::string::npos) << r.err;
  const Csv csv = read_csv(tmp / "o" / "results.csv");
  ASSERT_EQ(csv.rows.size(), 2u);
  EXPECT_EQ(csv.rows[0][csv.column("ate_runs")], "0");
  EXPECT_EQ(csv.rows[0][csv.column("ate_rmse_mean")], "");
  EXPECT_NE(csv.rows[1][csv.column("ate_rmse_mean")], "");
}

TEST(SweepWeightsCli, DatasetWithoutGroundTruthIsAnError) {
  ScratchDir tmp;
  fs::create_directories(tmp / "seq");
  fs::create_directory_symlink(kDemoData / "rgb", tmp / "seq" / "rgb");
  fs::copy_file(kDemoData / "rgb.txt", tmp / "seq" / "rgb.txt");
  const auto r = run_cli(tmp, "sweep '" + (tmp / "seq").string() + "' " + tiny_weights_flag() + " " +
                                  tiny_model_args() + " --sizes 3 --out '" + (tmp / "o").string() + "'");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("no groundtruth.txt; the ATE of each subset needs the ground-truth camera poses"),
            std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "o"));
}

TEST(SweepWeightsCli, UnusableWeightsAreRefusedBeforeAnyWork) {
  ScratchDir tmp;
  const std::string sweep = "sweep " + kSample + " --sizes 3 --out '" + (tmp / "o").string() + "' ";
  // The tiny checkpoint against VGGT-1B's shapes (no --config): the checkpoint validation error.
  auto r = run_cli(tmp, sweep + tiny_weights_flag() + " --target-size 56");
  EXPECT_EQ(r.rc, 1);
  for (const char* part : {"weights.safetensors", "mis-shaped", "expected ["})
    EXPECT_NE(r.err.find(part), std::string::npos) << part << " not in: " << r.err;
  r = run_cli(tmp, sweep + "--weights '" + (tmp / "none.safetensors").string() + "'");
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("none.safetensors: no such file"), std::string::npos) << r.err;
  write_bytes(tmp / "junk.safetensors", "not a checkpoint");
  r = run_cli(tmp, sweep + "--weights '" + (tmp / "junk.safetensors").string() + "' " + tiny_model_args());
  EXPECT_EQ(r.rc, 1);
  EXPECT_NE(r.err.find("junk.safetensors"), std::string::npos) << r.err;
  r = run_cli(tmp, sweep + tiny_model_args(), "env -u VGGT_EDGE_WEIGHTS");
  EXPECT_EQ(r.rc, 2);  // a usage error
  EXPECT_NE(r.err.find("pass --weights"), std::string::npos) << r.err;
  r = run_cli(tmp, sweep + tiny_weights_flag() + " --config '" + (kTinyDir / "config.json").string() + "' --target-size 50");
  EXPECT_EQ(r.rc, 2);  // a usage error
  EXPECT_NE(r.err.find("--target-size 50: must be a positive multiple of 14"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "o"));
}

}  // namespace
}  // namespace vge::test
