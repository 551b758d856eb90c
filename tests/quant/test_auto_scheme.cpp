// quant/auto_scheme.h on hand-made tables (host only): the grouping rule, the greedy choice
// within a byte budget (and its refusal of a budget nothing fits), the recorded reasons, and
// the table's file round trip with the refusal of a table measured on another checkpoint.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "quant/auto_scheme.h"
#include "io/test_safetensors_util.h"

namespace vge::test {
namespace {

namespace fs = std::filesystem;
using quant::Scheme;

TEST(AutoScheme, GroupsAreStackBlocksMergedOrTheirModule) {
  EXPECT_EQ(quant::sensitivity_group("aggregator.frame_blocks.7.attn.qkv.weight", 1), "aggregator.frame_blocks.7");
  EXPECT_EQ(quant::sensitivity_group("aggregator.frame_blocks.7.attn.qkv.weight", 4), "aggregator.frame_blocks.4-7");
  EXPECT_EQ(quant::sensitivity_group("aggregator.patch_embed.blocks.13.mlp.fc2.weight", 8),
            "aggregator.patch_embed.blocks.8-15");
  EXPECT_EQ(quant::sensitivity_group("depth_head.scratch.output_conv1.weight", 4), "depth_head.scratch.output_conv1");
  EXPECT_EQ(quant::sensitivity_group("depth_head.scratch.refinenet1.resConfUnit1.conv1.weight", 4),
            "depth_head.scratch.refinenet1");
  EXPECT_EQ(quant::sensitivity_group("camera_head.pose_branch.fc1.weight", 4), "camera_head.pose_branch.fc1");
  EXPECT_EQ(quant::sensitivity_group("w", 4), "w");
}

// Two groups of one [64, 256] weight each: "a" sensitive, "b" not.
struct Fixture {
  std::vector<io::TensorDecl> source{{"a.0.fc.weight", DType::F32, {64, 256}},
                                     {"b.0.fc.weight", DType::F32, {64, 256}},
                                     {"a.0.fc.bias", DType::F32, {64}}};
  quant::QuantizeOptions o;
  quant::SensitivityTable t;
  Fixture() {
    o.min_params = 0;
    t.groups = quant::sensitivity_groups(source, o, 1);
    auto err = [](double one_minus_corr) {
      quant::MeasuredError e;
      e.depth.corr = 1 - one_minus_corr;
      return e;
    };
    t.groups[0].measured = {{Scheme::Int4, err(1e-2)}, {Scheme::Int8, err(1e-4)}, {Scheme::Int8Group, err(2e-5)}};
    t.groups[1].measured = {{Scheme::Int4, err(1e-6)}, {Scheme::Int8, err(1e-7)}, {Scheme::Int8Group, err(1e-7)}};
  }
  uint64_t bytes(const std::string& name, Scheme s) const { return quant::stored_bytes({64, 256}, name, s, o); }
};

TEST(AutoScheme, GreedyUpgradesTheSensitiveGroupFirstWithinTheBudget) {
  Fixture f;
  ASSERT_EQ(f.t.groups.size(), 2u);
  const uint64_t fixed = 64 * 4;  // the bias, as stored
  const uint64_t i4 = f.bytes("x", Scheme::Int4), i8g = f.bytes("x", Scheme::Int8Group), h = f.bytes("x", Scheme::F16);
  EXPECT_EQ(i4, 64u * 128 + 64u * 4 * 4);
  EXPECT_EQ(i8g, 64u * 256 + 64u * 4 * 2);
  EXPECT_EQ(h, 64u * 256 * 2);
  // Room for "a" in int8g and "b" in int4: the sensitive one gets the bytes.
  auto p = quant::choose_auto_plan(f.t, f.source, f.o, fixed + i8g + i4);
  EXPECT_EQ(p.plan.at("a.0.fc.weight").scheme, Scheme::Int8Group);
  EXPECT_EQ(p.plan.at("b.0.fc.weight").scheme, Scheme::Int4);
  EXPECT_EQ(p.tensor_bytes, fixed + i8g + i4);
  // Scores in units of the output's int8-everywhere total (here depth only: 1e-4 + 1e-7).
  EXPECT_NEAR(p.predicted_score, (2e-5 + 1e-6) / (1e-4 + 1e-7), 1e-9);
  EXPECT_NE(p.plan.at("a.0.fc.weight").why.find("group a.0: measured score"), std::string::npos);
  EXPECT_NE(p.plan.at("a.0.fc.weight").why.find("upgraded to int8g"), std::string::npos)
      << p.plan.at("a.0.fc.weight").why;
  EXPECT_EQ(p.params.at(Scheme::Int8Group), 64 * 256);
  // A generous budget: everything ends in fp16 (score 0, assumed), never over the budget.
  p = quant::choose_auto_plan(f.t, f.source, f.o, fixed + 2 * h);
  EXPECT_EQ(p.plan.at("a.0.fc.weight").scheme, Scheme::F16);
  EXPECT_EQ(p.plan.at("b.0.fc.weight").scheme, Scheme::F16);
  // One byte short of int4 everywhere: refused, saying what the smallest takes.
  expect_error<Error>([&] { quant::choose_auto_plan(f.t, f.source, f.o, fixed + 2 * i4 - 1); },
                      {"--budget-gb", "the smallest precisions measured take"});
}

// Per-output targets: an output whose errors are small in absolute terms (pose_enc's) is not
// sacrificed to one with large ones. "a" moves depth by 1e-2 in int4 (5e-3 in int8g), "b" moves
// pose_enc by 1e-4 (1e-6): a plain sum of 1 − corr would upgrade "a"; in units of each output's
// int8 total (6e-3 for depth, 2e-6 for pose) "b"'s upgrade removes far more of its output's error.
TEST(AutoScheme, EachOutputCountsInUnitsOfItsOwnInt8Error) {
  Fixture f;
  auto depth = [](double d) {
    quant::MeasuredError e;
    e.depth.corr = 1 - d;
    return e;
  };
  auto pose = [](double d) {
    quant::MeasuredError e;
    e.pose_enc.corr = 1 - d;
    return e;
  };
  f.t.groups[0].measured = {{Scheme::Int4, depth(1e-2)}, {Scheme::Int8, depth(6e-3)}, {Scheme::Int8Group, depth(5e-3)}};
  f.t.groups[1].measured = {{Scheme::Int4, pose(1e-4)}, {Scheme::Int8, pose(2e-6)}, {Scheme::Int8Group, pose(1e-6)}};
  const uint64_t fixed = 64 * 4, i4 = f.bytes("x", Scheme::Int4), i8g = f.bytes("x", Scheme::Int8Group);
  const auto p = quant::choose_auto_plan(f.t, f.source, f.o, fixed + i8g + i4);
  EXPECT_EQ(p.plan.at("b.0.fc.weight").scheme, Scheme::Int8Group) << p.plan.at("b.0.fc.weight").why;
  EXPECT_EQ(p.plan.at("a.0.fc.weight").scheme, Scheme::Int4) << p.plan.at("a.0.fc.weight").why;
}

TEST(AutoScheme, AWeightOutsideTheTableIsAnError) {
  Fixture f;
  f.source.push_back({"c.0.fc.weight", DType::F32, {64, 256}});
  expect_error<Error>([&] { quant::choose_auto_plan(f.t, f.source, f.o, 1u << 30); },
                      {"c.0.fc.weight", "in no measured group"});
}

TEST(AutoScheme, TableRoundTripsAndRefusesAnotherCheckpoint) {
  Fixture f;
  const fs::path dir = fs::temp_directory_path() / ("vge_auto_scheme_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path ck = dir / "model.safetensors";
  std::ofstream(ck) << "twelve bytes";
  f.t.checkpoint = "model.safetensors";
  f.t.checkpoint_bytes = 12;
  f.t.calibration = "2 frames at 224x168";
  const fs::path table = quant::sensitivity_path(ck);
  EXPECT_EQ(table.filename(), "model.safetensors.sensitivity.json");
  quant::write_sensitivity(f.t, table, false);
  EXPECT_THROW(quant::write_sensitivity(f.t, table, false), Error) << "never over a file without --overwrite";
  const auto back = quant::read_sensitivity(table, ck);
  ASSERT_EQ(back.groups.size(), 2u);
  EXPECT_EQ(back.groups[0].tensors, f.t.groups[0].tensors);
  EXPECT_DOUBLE_EQ(back.groups[0].measured.at(Scheme::Int8).depth.corr, 1 - 1e-4);
  EXPECT_EQ(back.calibration, f.t.calibration);
  std::ofstream(ck, std::ios::app) << "!";  // the checkpoint changed since
  expect_error<Error>([&] { quant::read_sensitivity(table, ck); }, {table.string(), "measure again"});
  expect_error<Error>([&] { quant::read_sensitivity(dir / "none.json", ck); },
                      {"none.json", "--measure-sensitivity"});
  std::ofstream(dir / "bad.json") << "{\"format\": 3}";
  expect_error<Error>([&] { quant::read_sensitivity(dir / "bad.json", ck); }, {"bad.json", "not a sensitivity table"});
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vge::test
