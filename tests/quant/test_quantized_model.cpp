// quantize → infer end to end on the tiny-a fixture, for every scheme: the model loads each
// file directly (int8 / int4 weights stay quantised on the device: fewer device bytes), and its
// outputs stay within stated bounds of the fp32 model's. Metrics per output: max-abs error,
// relative RMSE (‖got − fp32‖ / ‖fp32‖) and Pearson correlation.
//
// Bounds: about 2-3× what this fixture measured when the test was written (the numbers are in
// each test), so a regression in the kernels or the schemes fails here. The tiny model's random
// weights are uniform, so int4's 16 levels cost ~6% per weight; the errors are what that does
// to outputs after 2 DINO + 4 aggregator layers and the heads (pose_enc is the most sensitive).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "eval/output_agreement.h"
#include "model/config.h"
#include "model/vggt.h"
#include "pipeline/sensitivity.h"
#include "quant/auto_scheme.h"
#include "quant/paper_int8.h"
#include "quant/quantize_checkpoint.h"
#include "quant/quantized_file.h"
#include "support/gpu_fixture.h"
#include "support/test_data.h"

namespace vge::test {
namespace {

namespace fs = std::filesystem;
const std::string kDir = vge::test::data_dir().string() + "/golden/tiny-a/";

struct ModelRun {
  model::VggtOutputs out;
  size_t device_bytes = 0;
};

ModelRun forward(const fs::path& weights) {
  Context& ctx = context();
  const auto cfg = model::load_config(kDir + "config.json");
  io::SafetensorsFile inputs(kDir + "inputs.safetensors");
  auto file = std::make_shared<io::SafetensorsFile>(weights);
  model::Weights w(ctx, file);
  w.set_streaming(false);
  const auto img = inputs.to_f32("images");
  Tensor images = Tensor::from_host(ctx, inputs.info("images").shape, img.data(), "images");
  model::HeadSet heads = model::HeadSet::all();
  heads.track = false;
  model::Vggt vggt(w, cfg, heads);
  Recorder rec(ctx);
  ModelRun r;
  r.out = vggt.forward(rec, images);
  r.device_bytes = w.device_bytes();
  return r;
}

const ModelRun& fp32() {
  static const ModelRun r = forward(kDir + "weights.safetensors");
  return r;
}

// The most device bytes a quantised run may take, as a share of the fp32 run's, where `at8` is the
// bound at 8 lanes. The rotate kernel pads each row to one step of S lanes × 16 bytes (ops/gemm_weight.h):
// at 16 lanes (LP_NATIVE_VECTOR_WIDTH=512, set on AVX-512 hosts) a 64-wide row of the tiny model is 256
// int8 values, as many bytes as its 64 fp32 values, so the share rises (measured 58-61 %). A weight
// dequantised to fp32 on upload would still be >= 100 %.
size_t quantised_bytes_bound(size_t at8_percent) {
  const size_t percent = context().caps().subgroup_size > 8 ? 70 : at8_percent;
  return fp32().device_bytes * percent / 100;
}

fs::path temp(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("vge_quant_model_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

struct Bounds {
  double rel_rmse, min_corr;
};

// Compares the four outputs with fp32, prints the table row, checks the bounds.
void check(const char* scheme, const ModelRun& r, const std::map<std::string, Bounds>& bounds) {
  const auto& ref = fp32().out;
  const std::pair<const char*, std::pair<const std::vector<float>*, const std::vector<float>*>> outs[] = {
      {"pose_enc", {&r.out.pose_enc, &ref.pose_enc}},
      {"depth", {&r.out.depth, &ref.depth}},
      {"depth_conf", {&r.out.depth_conf, &ref.depth_conf}},
      {"world_points", {&r.out.world_points, &ref.world_points}}};
  for (const auto& [name, pr] : outs) {
    ASSERT_EQ(pr.first->size(), pr.second->size()) << name;
    const eval::OutputAgreement m = eval::agreement(*pr.first, *pr.second);
    std::printf("[quant] %-10s %-12s max-abs %.3e  rel-RMSE %.3e  corr %.6f\n", scheme, name, m.max_abs, m.rel_rmse,
                m.corr);
    const Bounds& b = bounds.at(name);
    EXPECT_LE(m.rel_rmse, b.rel_rmse) << scheme << " " << name;
    EXPECT_GE(m.corr, b.min_corr) << scheme << " " << name;
    EXPECT_TRUE(std::isfinite(m.max_abs)) << scheme << " " << name;
  }
  std::printf("[quant] %-10s device bytes of weights %zu (fp32 model: %zu)\n", scheme, r.device_bytes,
              fp32().device_bytes);
}

TEST(QuantizedModel, Int8MatchesFp32) {
  quant::QuantizeOptions o;
  o.min_params = 0;  // every Linear and conv weight of the tiny model
  const fs::path f = temp("int8.safetensors");
  quant::quantize_checkpoint(kDir + "weights.safetensors", f, o);
  const ModelRun r = forward(f);
  // Measured: rel-RMSE 1.0e-2 / 1.8e-4 / 5.6e-5 / 2.3e-3, corr >= 0.99994.
  check("int8", r, {{"pose_enc", {2.5e-2, 0.9995}}, {"depth", {5e-4, 0.9995}}, {"depth_conf", {2e-4, 0.9995}},
                    {"world_points", {5e-3, 0.9995}}});
  EXPECT_LT(r.device_bytes, quantised_bytes_bound(45)) << "int8 weights should stay int8 on the device";
}

TEST(QuantizedModel, Int4Group32MatchesFp32Loosely) {
  quant::QuantizeOptions o;
  o.scheme = quant::Scheme::Int4;
  o.group = 32;
  o.min_params = 0;
  const fs::path f = temp("int4.safetensors");
  quant::quantize_checkpoint(kDir + "weights.safetensors", f, o);
  const ModelRun r = forward(f);
  // Measured: rel-RMSE 0.18 / 2.5e-3 / 4.5e-4 / 2.3e-2, corr 0.985 / 0.997 / 0.991 / 0.9996.
  check("int4-g32", r, {{"pose_enc", {0.35, 0.97}}, {"depth", {6e-3, 0.993}}, {"depth_conf", {1.5e-3, 0.98}},
                        {"world_points", {5e-2, 0.999}}});
  // (Measured 35% at 8 lanes: the tiny model's short rows are padded to whole 128-byte rotation blocks, and
  // its fp32 norms / embeddings weigh more than in VGGT-1B, where int4 is ~18% of fp32.)
  EXPECT_LT(r.device_bytes, quantised_bytes_bound(40)) << "int4 weights should stay int4 on the device";
}

TEST(QuantizedModel, Int8GroupsMatchFp32AtLeastAsWellAsInt8) {
  quant::QuantizeOptions o;
  o.scheme = quant::Scheme::Int8Group;
  o.group8 = 32;  // the tiny model's K are 64..1024: several groups per row
  o.min_params = 0;
  const fs::path f = temp("int8g.safetensors");
  quant::quantize_checkpoint(kDir + "weights.safetensors", f, o);
  const ModelRun r = forward(f);
  // Measured: rel-RMSE 9.4e-3 / 1.1e-4 / 3.2e-5 / 3.9e-3, corr 0.99996 / 0.99997 / 0.99996 / 0.99999
  // (int8 per channel: 1.0e-2 / 1.8e-4 / 5.6e-5 / 2.3e-3).
  check("int8g-g32", r, {{"pose_enc", {2.5e-2, 0.9998}}, {"depth", {3e-4, 0.9999}}, {"depth_conf", {1e-4, 0.9999}},
                         {"world_points", {1e-2, 0.99995}}});
  EXPECT_LT(r.device_bytes, quantised_bytes_bound(50)) << "int8g weights should stay int8 on the device";
}

// A per-tensor plan (what --scheme auto writes): fp16, int8 groups, int4 and fp32 in one file,
// each weight executed in its own format.
TEST(QuantizedModel, MixedPlanRunsEachWeightInItsPrecision) {
  quant::QuantizeOptions o;
  o.min_params = 0;
  o.group = 32;
  o.group8 = 32;
  io::SafetensorsFile src(kDir + "weights.safetensors");
  size_t i = 0;
  for (const auto& name : src.names()) {
    if (!quant::quantizes(name, src.info(name).shape, o)) continue;
    static const std::optional<quant::Scheme> cycle[] = {quant::Scheme::F16, quant::Scheme::Int8Group,
                                                         quant::Scheme::Int8, std::nullopt};
    o.plan[name] = {cycle[i++ % 4], "test cycle"};
  }
  const fs::path f = temp("mixed.safetensors");
  quant::quantize_checkpoint(kDir + "weights.safetensors", f, o);
  const ModelRun r = forward(f);
  // Measured: rel-RMSE 4.8e-3 / 8.7e-5 / 3.0e-5 / 2.1e-3, corr >= 0.99997.
  check("mixed", r, {{"pose_enc", {1.5e-2, 0.99995}}, {"depth", {2.5e-4, 0.9999}}, {"depth_conf", {1e-4, 0.9999}},
                     {"world_points", {6e-3, 0.99999}}});
  EXPECT_LT(r.device_bytes, fp32().device_bytes);
}

// The sensitivity pass on tiny-a: one shipped test frame at 56 px, 2 blocks per group, every
// weight quantisable, groups of 32 (int4 and int8g).
pipeline::SensitivityOptions tiny_sensitivity_options() {
  pipeline::SensitivityOptions so;
  so.weights = kDir + "weights.safetensors";
  so.config = kDir + "config.json";
  so.frames = {(vge::test::data_dir() / "frames/tum_fr3_office_160/rgb/1341847980.722988.jpg").string()};
  so.target_size = 56;
  so.blocks_per_group = 2;
  so.quant.min_params = 0;
  so.quant.group = 32;
  so.quant.group8 = 32;
  return so;
}

// The sensitivity pass and --scheme auto end to end: measured on one shipped test frame, a
// plan within a budget between int4 and int8 everywhere, and the file it gives against fp32.
TEST(QuantizedModel, MeasuredSensitivityPlansAFileWithinItsBudget) {
  pipeline::SensitivityOptions so = tiny_sensitivity_options();
  so.precisions = {quant::Scheme::Int4, quant::Scheme::Int8Group};
  size_t forwards = 0;
  so.progress = [&](size_t done, size_t total, const std::string&) { forwards = done; EXPECT_LE(done, total); };
  const quant::SensitivityTable t = pipeline::measure_sensitivity(so);
  ASSERT_FALSE(t.groups.empty());
  size_t measured = 0;
  double int4_total = 0, int8g_total = 0;
  for (const auto& g : t.groups) {
    if (g.measured.empty()) {
      EXPECT_TRUE(g.name.starts_with("track_head")) << g.name << " should have been measured";
      continue;
    }
    ++measured;
    int4_total += g.measured.at(quant::Scheme::Int4).score();
    int8g_total += g.measured.at(quant::Scheme::Int8Group).score();
  }
  EXPECT_EQ(forwards, 1 + 2 * measured);
  std::printf("[quant] sensitivity: %zu groups (%zu measured), %.1f s; sum of scores int4 %.3g, int8g %.3g\n",
              t.groups.size(), measured, t.seconds, int4_total, int8g_total);
  EXPECT_GT(int4_total, 4 * int8g_total) << "int4 should move the outputs far more than int8 groups";

  quant::QuantizeOptions o = so.quant;
  io::SafetensorsFile src(so.weights);
  std::vector<io::TensorDecl> source;
  uint64_t int4_bytes = 0, int8g_bytes = 0;
  for (const auto& name : src.names()) {
    const auto& info = src.info(name);
    source.push_back({name, *info.dtype, info.shape});
    const bool q = quant::quantizes(name, info.shape, o);
    int4_bytes += q ? quant::stored_bytes(info.shape, name, quant::Scheme::Int4, o) : info.bytes();
    int8g_bytes += q ? quant::stored_bytes(info.shape, name, quant::Scheme::Int8Group, o) : info.bytes();
  }
  const uint64_t budget = (int4_bytes + int8g_bytes) / 2;
  const quant::AutoPlan plan = quant::choose_auto_plan(t, source, o, budget);
  EXPECT_LE(plan.tensor_bytes, budget);
  o.plan = plan.plan;
  const fs::path f = temp("auto.safetensors");
  const auto rep = quant::quantize_checkpoint(so.weights, f, o);
  EXPECT_LE(rep.output_bytes, budget + 200000) << "tensor bytes within the budget, plus the header";
  const ModelRun r = forward(f);
  // Measured (a budget below int8 everywhere): rel-RMSE 3.6e-2 / 6.7e-5 / 2.5e-5 / 2.6e-3,
  // corr 0.99938 / 0.99998 / 0.99999 / 0.99999; the pass took ~40 s here (84 forwards).
  check("auto", r, {{"pose_enc", {0.1, 0.998}}, {"depth", {2e-4, 0.9999}}, {"depth_conf", {1e-4, 0.99995}},
                    {"world_points", {8e-3, 0.99995}}});
}

// A head's weights can move only that head's output: its forwards run that head alone and the
// other outputs' errors are exactly zero. --groups re-measures some groups (here the camera head
// at another size) into an existing table: those groups get the new measurements and record
// their calibration, every other group keeps its own; a table of another grouping is refused.
TEST(QuantizedModel, HeadGroupsMoveOnlyTheirOutputAndReMeasuredGroupsMergeIntoTheTable) {
  pipeline::SensitivityOptions so = tiny_sensitivity_options();
  so.precisions = {quant::Scheme::Int8Group};
  const quant::SensitivityTable base = pipeline::measure_sensitivity(so);
  auto group = [](const quant::SensitivityTable& t, const std::string& prefix) -> const quant::SensitivityGroup& {
    for (const auto& g : t.groups)
      if (g.name.starts_with(prefix)) return g;
    throw Error("no group " + prefix);
  };
  const auto& depth = group(base, "depth_head.scratch").measured.at(quant::Scheme::Int8Group);
  EXPECT_LT(depth.depth.corr, 1.0);
  EXPECT_EQ(depth.pose_enc.corr, 1.0);
  EXPECT_EQ(depth.world_points.rel_rmse, 0.0);
  const auto& camera = group(base, "camera_head").measured.at(quant::Scheme::Int8Group);
  EXPECT_LT(camera.pose_enc.corr, 1.0);
  EXPECT_EQ(camera.depth.corr, 1.0);
  const auto& frame = group(base, "aggregator.frame_blocks").measured.at(quant::Scheme::Int8Group);
  EXPECT_LT(frame.pose_enc.corr, 1.0);
  EXPECT_GT(frame.depth.rel_rmse, 0.0);
  EXPECT_GT(frame.world_points.rel_rmse, 0.0);

  pipeline::SensitivityOptions again = so;
  again.target_size = 70;
  again.only = {"camera_head"};
  again.update = &base;
  size_t forwards = 0, camera_groups = 0;
  for (const auto& g : base.groups) camera_groups += g.name.starts_with("camera_head");
  again.progress = [&](size_t done, size_t, const std::string&) { forwards = done; };
  const quant::SensitivityTable merged = pipeline::measure_sensitivity(again);
  EXPECT_EQ(forwards, 1 + camera_groups);
  ASSERT_EQ(merged.groups.size(), base.groups.size());
  for (size_t i = 0; i < merged.groups.size(); ++i) {
    const auto& m = merged.groups[i];
    const auto& b = base.groups[i];
    if (m.name.starts_with("camera_head")) {
      EXPECT_NE(m.calibration.find("70x"), std::string::npos) << m.name << ": " << m.calibration;
      EXPECT_NE(m.measured.at(quant::Scheme::Int8Group).pose_enc.rel_rmse, b.measured.at(quant::Scheme::Int8Group).pose_enc.rel_rmse)
          << m.name << ": measured again at another size";
    } else {
      EXPECT_TRUE(m.calibration.empty()) << m.name;
      if (!b.measured.empty()) {
        EXPECT_EQ(m.measured.at(quant::Scheme::Int8Group).score(), b.measured.at(quant::Scheme::Int8Group).score()) << m.name;
      }
    }
  }
  const fs::path table = temp("merged.sensitivity.json");
  quant::write_sensitivity(merged, table, true);
  EXPECT_EQ(quant::read_sensitivity(table, so.weights).groups.front().calibration, merged.groups.front().calibration);

  pipeline::SensitivityOptions other = again;
  other.blocks_per_group = 1;  // another grouping than the table's
  EXPECT_THROW(pipeline::measure_sensitivity(other), Error);
}

TEST(QuantizedModel, PaperInt8ReconstructionMatchesFp32) {
  quant::PaperInt8Options o;
  o.min_params = 4096;
  const fs::path dir = temp("paper"), rec = temp("paper.safetensors");
  quant::quantize_paper_int8(kDir + "weights.safetensors", dir, o);
  quant::reconstruct_paper_int8(dir, rec);
  const ModelRun r = forward(rec);
  // Measured: rel-RMSE 5.1e-3 / 2.2e-7 / 9.9e-8 / 4.2e-4 (the depth head stays FP32 by name), corr >= 0.99999.
  check("paper-int8", r, {{"pose_enc", {1.2e-2, 0.9999}}, {"depth", {1e-6, 0.9999}}, {"depth_conf", {1e-6, 0.9999}},
                          {"world_points", {1e-3, 0.9999}}});
  // The paper's point: device memory does not shrink (weights are dequantised when loading).
  EXPECT_EQ(r.device_bytes, fp32().device_bytes);
}

}  // namespace
}  // namespace vge::test
