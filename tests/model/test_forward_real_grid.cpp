// The golden case tiny-a-518x392: tiny-a's model (config and weights) on 2 frames of 518×392, the
// real patch grid of VGGT (37 columns × 28 rows; DINO's 4×4 pos embed upsampled with antialias),
// camera, depth and point heads, against the official PyTorch outputs
// (tests/data/golden/tiny-a-518x392/README.md, made by tools/golden/make_real_grid_fixture.py).
// Also the kept aggregator layers in fp16 (what S ≥ 16 at 518² uses on a 2 GiB device): the
// heads' outputs within the stated bound of the official fp32 ones.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "model/vggt.h"
#include "support/scoped_env.h"
#include "tiny_a_fixture.h"
#include "support/test_data.h"

namespace vge::test {
namespace {

const std::string kCase = vge::test::data_dir().string() + "/golden/tiny-a-518x392/";

// The case's fp32-vs-fp64 max abs error relative to max |ref| (README table).
double noise_floor(const std::string& name) {
  static const std::map<std::string, double> floors = {{"pose_enc", 2.09e-07},       {"depth", 1.81e-07},
                                                       {"depth_conf", 1.10e-07},     {"world_points", 6.10e-07},
                                                       {"world_points_conf", 1.18e-07}};
  return floors.at(name);
}

double relative_error(const std::vector<float>& got, const std::vector<float>& want, size_t* non_finite) {
  double max_abs = 0, max_ref = 0;
  for (size_t i = 0; i < want.size(); ++i) {
    if (!std::isfinite(got[i])) ++*non_finite;
    max_abs = std::max(max_abs, double(std::fabs(got[i] - want[i])));
    max_ref = std::max(max_ref, double(std::fabs(want[i])));
  }
  return max_abs / max_ref;
}

model::VggtOutputs run_case() {
  Context& ctx = context();
  io::SafetensorsFile inputs(kCase + "inputs.safetensors");
  model::Weights weights(ctx, tiny_a().weights);
  // Stored as uint8 (the images are uint8-valued): the official float32 inputs are exactly k / 255.
  const auto u8 = inputs.data("images_u8");
  std::vector<float> img(u8.size());
  for (size_t i = 0; i < u8.size(); ++i) img[i] = float(double(std::to_integer<int>(u8[i])) / 255.0);
  Tensor images = Tensor::from_host(ctx, inputs.info("images_u8").shape, img.data(), "images");
  model::HeadSet heads = model::HeadSet::all();
  heads.track = false;
  Recorder rec(ctx);
  return model::Vggt(weights, tiny_a().cfg, heads).forward(rec, images);
}

void expect_outputs(const model::VggtOutputs& out, double fixed_tol, const std::string& what) {
  io::SafetensorsFile outputs(kCase + "outputs.safetensors");
  const std::vector<std::pair<std::string, const std::vector<float>*>> checks = {
      {"pose_enc", &out.pose_enc},         {"depth", &out.depth},
      {"depth_conf", &out.depth_conf},     {"world_points", &out.world_points},
      {"world_points_conf", &out.world_points_conf}};
  for (const auto& [name, got] : checks) {
    const auto want = outputs.to_f32(name);
    ASSERT_EQ(got->size(), want.size()) << name;
    size_t bad = 0;
    const double rel = relative_error(*got, want, &bad);
    const double tol = fixed_tol > 0 ? fixed_tol : std::max(10 * noise_floor(name), 1e-5);
    EXPECT_EQ(bad, 0u) << name << ": non-finite values";
    EXPECT_LE(rel, tol) << what << " " << name;
    std::printf("[fixture] %s %-20s rel err %.2e (tol %.1e)\n", what.c_str(), name.c_str(), rel, tol);
  }
}

TEST(TinyARealGrid, MatchesTheOfficialModelAt518x392) {
  const model::VggtOutputs out = run_case();
  EXPECT_EQ(out.layer_storage, DType::F32);
  expect_outputs(out, 0, "fp32 layers");
}

TEST(TinyARealGrid, Fp16KeptLayersStayWithinTheirBound) {
  if (!context().caps().storage_16bit) GTEST_SKIP() << "device without 16-bit storage";
  ScopedEnv fp16("VGGT_EDGE_LAYER_STORAGE", "fp16");
  const model::VggtOutputs out = run_case();
  ASSERT_EQ(out.layer_storage, DType::F16);
  // One fp16 rounding of the heads' inputs (2^-11 relative), through the DPT and camera heads.
  expect_outputs(out, 2e-3, "fp16 layers");  // measured: pose_enc 2.4e-4, the dense outputs <= 5e-5
}

}  // namespace
}  // namespace vge::test
