// The metadata of a quantised checkpoint (quant/quantized_file.h) is a file's text: malformed
// shapes and group sizes are vge::Errors naming the file, the weight and the metadata key,
// never a division by zero or a std::stoll exception ("internal error: stoll" in the CLI).
// Regressions of the audit and of tools/fuzz.sh (fuzz_quantized_file). Host-only: the
// headers are checked without data (io::SafetensorsFile::header_only).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "io/test_safetensors_util.h"
#include "quant/quantized_file.h"

namespace vge::test {
namespace {

using nlohmann::json;
const std::string kW = "aggregator.frame_blocks.0.attn.qkv.weight";
const std::string kFile = "q/quantized.safetensors";

// An int4 file's header: one linear weight [N=2, K=8] in one group of `group`, with its
// layout entry replaced by `layout` when given.
std::string int4_header(const std::string& group, const std::string& layout = "linear 2x8") {
  json h;
  h["__metadata__"] = {{quant::kFormatKey, quant::kFormatValue}, {quant::kSchemeKey, "int4"},
                       {quant::kGroupKey, group}, {quant::layout_key(kW), layout}};
  h[quant::q4_name(kW)] = {{"dtype", "U8"}, {"shape", {2, 4}}, {"data_offsets", {0, 8}}};
  h[quant::q4_groups_name(kW)] = {{"dtype", "I32"}, {"shape", {2, 1}}, {"data_offsets", {8, 16}}};
  return h.dump();
}

void expect_metadata_error(const std::string& header, std::initializer_list<std::string_view> parts) {
  const auto file = io::SafetensorsFile::header_only(kFile, header);
  expect_error<Error>([&] { quant::find_quantized(file, kW); }, parts);
}

TEST(QuantizedFileMetadata, AWellFormedInt4WeightIsRead) {
  const auto file = io::SafetensorsFile::header_only(kFile, int4_header("8"));
  const auto q = quant::find_quantized(file, kW);
  ASSERT_TRUE(q);
  EXPECT_EQ(q->scheme, quant::Scheme::Int4);
  EXPECT_EQ(q->original, (Shape{2, 8}));
  EXPECT_EQ(q->group, 8);
}

// The audit's finding: "vggt_edge.group" = "0" divided by zero computing the group count.
TEST(QuantizedFileMetadata, GroupZeroIsAnErrorNotADivisionByZero) {
  expect_metadata_error(int4_header("0"), {kFile + ": quantised weight " + kW, "vggt_edge.group '0'",
                                           "is not a positive group size"});
}

TEST(QuantizedFileMetadata, NonNumericOrHugeGroupsAreErrorsNotStollExceptions) {
  for (const std::string g : {"", "abc", "8x", "-4", "99999999999999999999", " 8"})
    expect_metadata_error(int4_header(g), {kFile + ": quantised weight " + kW, "vggt_edge.group '" + g + "'"});
}

// The audit's finding: std::stoll threw std::invalid_argument / out_of_range on these.
TEST(QuantizedFileMetadata, MalformedDimensionsNameTheFileAndTheMetadataKey) {
  for (const std::string dims : {"2xabc", "x8", "2x", "", "2x-8", "2x0", "99999999999999999999x8", "2x8y"})
    expect_metadata_error(int4_header("8", "linear " + dims),
                          {kFile + ": quantised weight " + kW + ": metadata vggt_edge.q:" + kW, "shape '" + dims + "'"});
}

TEST(QuantizedFileMetadata, ShapesWhoseSizeOverflowsAreRefused) {
  // 2^32 x 2^32 elements: the product (and N * K, K + group - 1 after it) would overflow int64.
  expect_metadata_error(int4_header("8", "linear 4294967296x4294967296"), {"has more than 2^48 elements"});
}

TEST(QuantizedFileMetadata, ConvLayoutsNeedFourDimensions) {
  expect_metadata_error(int4_header("8", "conv2d 2x8"), {"shape '2x8' is not 4-D, as layout conv2d needs"});
}

}  // namespace
}  // namespace vge::test
