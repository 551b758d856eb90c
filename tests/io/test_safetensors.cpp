// safetensors reader: every corruption is refused at open with a message that
// names the file and the tensor; well-formed files are read zero-copy.
#include "io/safetensors.h"

#include <gtest/gtest.h>

#include <cstring>
#include <span>

#include "io/atomic_file.h"
#include "test_safetensors_util.h"

namespace vge::io {
namespace {

using test::expect_error;
using test::raw_safetensors;
using test::ScratchDir;
using test::write_bytes;

// Opening `content` must fail mentioning the file and every part.
void expect_rejected(const ScratchDir& dir, std::string_view content, std::initializer_list<std::string_view> parts) {
  const auto path = dir / "model.safetensors";
  write_bytes(path, content);
  expect_error<SafetensorsError>([&] { SafetensorsFile f(path); }, {path.string() + ": "});
  expect_error<SafetensorsError>([&] { SafetensorsFile f(path); }, parts);
}

// Two F32 tensors: a [2] at [0,8], b [2,1] at [8,16].
const std::string kGoodHeader =
    R"({"__metadata__":{"format":"pt"},"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},)"
    R"("b":{"dtype":"F32","shape":[2,1],"data_offsets":[8,16]}})";

std::string four_floats() {
  const float v[4] = {1.f, -2.f, 3.5f, 0.25f};
  return std::string(reinterpret_cast<const char*>(v), sizeof v);
}

TEST(Safetensors, ReadsAWellFormedFile) {
  ScratchDir dir;
  const auto path = dir / "ok.safetensors";
  write_bytes(path, raw_safetensors(kGoodHeader, four_floats()));
  SafetensorsFile f(path);
  ASSERT_EQ(f.names(), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(f.metadata().at("format"), "pt");
  EXPECT_EQ(f.info("b").shape, (Shape{2, 1}));
  EXPECT_EQ(f.info("b").bytes(), 8u);
  EXPECT_EQ(f.dtype("a"), DType::F32);
  EXPECT_EQ(f.to_f32("b"), (std::vector<float>{3.5f, 0.25f}));
  EXPECT_EQ(f.data_section_bytes(), 16u);
  EXPECT_FALSE(f.contains("c"));
  expect_error<SafetensorsError>([&] { f.info("c"); }, {path.string(), "tensor c: not in the file"});
}

TEST(Safetensors, DataIsAZeroCopyViewOfTheFileBytes) {
  ScratchDir dir;
  const auto path = dir / "ok.safetensors";
  const std::string content = raw_safetensors(kGoodHeader, four_floats());
  write_bytes(path, content);
  SafetensorsFile f(path);
  const auto a = f.data("a"), b = f.data("b");
  ASSERT_EQ(a.size(), 8u);
  // Adjacent in memory as in the file: the span points into the mapping, not a copy.
  EXPECT_EQ(a.data() + 8, b.data());
  EXPECT_EQ(std::memcmp(b.data(), content.data() + 8 + kGoodHeader.size() + 8, 8), 0);
}

TEST(Safetensors, DroppedPagesAreReadAgainFromTheFile) {
  ScratchDir dir;
  const auto path = dir / "ok.safetensors";
  write_bytes(path, raw_safetensors(kGoodHeader, four_floats()));
  SafetensorsFile f(path);
  const auto before = f.to_f32("a");
  f.drop_pages("a");
  EXPECT_EQ(f.to_f32("a"), before);
  EXPECT_EQ(f.to_f32("b"), (std::vector<float>{3.5f, 0.25f})) << "a neighbour sharing the page";
}

TEST(Safetensors, NamesFollowTheDataOrderNotTheHeaderOrder) {
  ScratchDir dir;
  const auto path = dir / "order.safetensors";
  write_bytes(path, raw_safetensors(R"({"z":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},)"
                                    R"("a":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})",
                                    std::string(8, '\0')));
  EXPECT_EQ(SafetensorsFile(path).names(), (std::vector<std::string>{"z", "a"}));
}

TEST(Safetensors, MissingFileIsAnIoError) {
  ScratchDir dir;
  expect_error<IoError>([&] { SafetensorsFile f(dir / "absent.safetensors"); }, {"absent.safetensors", "cannot open"});
}

TEST(Safetensors, RejectsAnEmptyFile) {
  ScratchDir dir;
  expect_rejected(dir, "", {"file is 0 bytes, shorter than the 8-byte header length"});
}

TEST(Safetensors, RejectsAFileTruncatedInsideTheLength) {
  ScratchDir dir;
  expect_rejected(dir, std::string(5, '\x01'), {"file is 5 bytes"});
}

TEST(Safetensors, RejectsAFileTruncatedInsideTheData) {
  ScratchDir dir;
  // The header promises 16 bytes of data, the file has 12.
  expect_rejected(dir, raw_safetensors(kGoodHeader, four_floats().substr(0, 12)),
                  {"tensor b: data_offsets [8,16] exceed the data section of 12 bytes"});
}

TEST(Safetensors, RejectsAHeaderLengthBeyondTheFile) {
  ScratchDir dir;
  expect_rejected(dir, test::le_u64(1000) + "{}", {"header length 1000 extends past the end of the file (10 bytes)"});
}

TEST(Safetensors, RejectsAnInsaneHeaderLength) {
  ScratchDir dir;
  expect_rejected(dir, test::le_u64(uint64_t(1) << 40) + "{}",
                  {"not a safetensors file (", "header length of 1099511627776 bytes, over the 100000000-byte limit"});
}

// The audit's finding: a text file passed as weights got "header length 7020383316942810990 ...",
// which says nothing about what is wrong. Its first 8 bytes read as a huge length: the file is
// not of this format, and the message says so first.
TEST(Safetensors, ATextFileIsNotASafetensorsFile) {
  ScratchDir dir;
  const auto path = dir / "points.ply";
  write_bytes(path, "ply\nformat ascii 1.0\nelement vertex 0\nend_header\n");
  expect_error<SafetensorsError>([&] { SafetensorsFile f(path); },
                                 {path.string() + ": not a safetensors file (its first 8 bytes give a header length"});
}

TEST(Safetensors, RejectsGarbageJson) {
  ScratchDir dir;
  expect_rejected(dir, raw_safetensors("{garbage", ""), {"header is not valid JSON"});
  expect_rejected(dir, raw_safetensors("[1, 2]", ""), {"header is not a JSON object"});
  expect_rejected(dir, raw_safetensors("\x89PNG\r\n", ""), {"header is not a JSON object"});
}

TEST(Safetensors, RejectsAnUnknownDtype) {
  ScratchDir dir;
  expect_rejected(dir, raw_safetensors(R"({"w":{"dtype":"Q4_0","shape":[2],"data_offsets":[0,2]}})", "xx"),
                  {"tensor w: unknown dtype 'Q4_0'"});
}

TEST(Safetensors, RejectsOffsetsOutOfRange) {
  ScratchDir dir;
  expect_rejected(dir,
                  raw_safetensors(R"({"aggregator.x":{"dtype":"F32","shape":[100],"data_offsets":[0,400]}})",
                                  std::string(16, '\0')),
                  {"tensor aggregator.x: data_offsets [0,400] exceed the data section of 16 bytes"});
  expect_rejected(dir, raw_safetensors(R"({"x":{"dtype":"F32","shape":[0],"data_offsets":[8,4]}})", std::string(8, '\0')),
                  {"tensor x: data_offsets [8,4] end before begin"});
  expect_rejected(dir, raw_safetensors(R"({"x":{"dtype":"F32","shape":[1],"data_offsets":[0,-4]}})", ""),
                  {"tensor x: 'data_offsets' must be two non-negative integers"});
}

TEST(Safetensors, RejectsASizeThatDisagreesWithTheShape) {
  ScratchDir dir;
  expect_rejected(dir, raw_safetensors(R"({"w":{"dtype":"F32","shape":[2,2],"data_offsets":[0,12]}})", std::string(12, '\0')),
                  {"tensor w: data_offsets [0,12] hold 12 bytes but shape [2, 2] of F32 needs 16"});
}

TEST(Safetensors, RejectsAShapeWhoseByteCountOverflows) {
  ScratchDir dir;
  expect_rejected(dir,
                  raw_safetensors(R"({"w":{"dtype":"F32","shape":[4294967296,4294967296],"data_offsets":[0,0]}})", ""),
                  {"tensor w: shape [4294967296, 4294967296] is too large"});
}

TEST(Safetensors, RejectsBadShapes) {
  ScratchDir dir;
  expect_rejected(dir, raw_safetensors(R"({"w":{"dtype":"F32","shape":[2,-1],"data_offsets":[0,0]}})", ""),
                  {"tensor w: shape [2,-1] has a negative dimension"});
  expect_rejected(dir, raw_safetensors(R"({"w":{"dtype":"F32","shape":[1.5],"data_offsets":[0,0]}})", ""),
                  {"tensor w: shape [1.5] has a non-integer dimension"});
  expect_rejected(dir, raw_safetensors(R"({"w":{"dtype":"F32","data_offsets":[0,0]}})", ""),
                  {"tensor w: missing or non-array 'shape'"});
}

TEST(Safetensors, RejectsOverlappingTensors) {
  ScratchDir dir;
  expect_rejected(dir,
                  raw_safetensors(R"({"a":{"dtype":"F32","shape":[4],"data_offsets":[0,16]},)"
                                  R"("b":{"dtype":"F32","shape":[4],"data_offsets":[8,24]}})",
                                  std::string(24, '\0')),
                  {"tensor b: data_offsets [8,24] overlap tensor a [0,16]"});
}

TEST(Safetensors, RejectsHolesAndTrailingBytes) {
  ScratchDir dir;
  // The format requires the data section to be exactly covered (no polyglot files).
  expect_rejected(dir,
                  raw_safetensors(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},)"
                                  R"("b":{"dtype":"F32","shape":[1],"data_offsets":[8,12]}})",
                                  std::string(12, '\0')),
                  {"tensor b: data_offsets [8,12] leave bytes [4,8) of the data section unused"});
  expect_rejected(dir, raw_safetensors(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", std::string(9, '\0')),
                  {"the data section has 9 bytes but the tensors cover 4"});
}

TEST(Safetensors, RejectsDuplicateNames) {
  ScratchDir dir;
  expect_rejected(dir,
                  raw_safetensors(R"({"w":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},)"
                                  R"("w":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})",
                                  std::string(8, '\0')),
                  {"tensor w: appears twice in the header"});
}

TEST(Safetensors, RejectsMalformedEntriesAndMetadata) {
  ScratchDir dir;
  expect_rejected(dir, raw_safetensors(R"({"w":[1,2]})", ""), {"tensor w: header entry is not an object"});
  expect_rejected(dir, raw_safetensors(R"({"w":{"dtype":"F32","shape":[],"data_offsets":[0,4],"extra":1}})", "abcd"),
                  {"tensor w: unexpected key 'extra'"});
  expect_rejected(dir, raw_safetensors(R"({"w":{"dtype":7,"shape":[],"data_offsets":[0,4]}})", "abcd"),
                  {"tensor w: missing or non-string 'dtype'"});
  expect_rejected(dir, raw_safetensors(R"({"__metadata__":{"n":3}})", ""), {"__metadata__.n is not a string"});
  expect_rejected(dir, raw_safetensors(R"({"__metadata__":[]})", ""), {"__metadata__ is not a JSON object"});
}

TEST(Safetensors, ReadsUnsupportedDtypesButRefusesToUseThem) {
  ScratchDir dir;
  const auto path = dir / "ints.safetensors";
  write_bytes(path, raw_safetensors(R"({"flags":{"dtype":"BOOL","shape":[2],"data_offsets":[0,2]},)"
                                    R"("ids":{"dtype":"I16","shape":[2],"data_offsets":[2,6]},)"
                                    R"("u":{"dtype":"U16","shape":[1],"data_offsets":[6,8]}})",
                                    std::string(8, '\x01')));
  SafetensorsFile f(path);
  EXPECT_EQ(f.size(), 3u);
  EXPECT_EQ(f.info("ids").dtype_name, "I16");
  EXPECT_FALSE(f.info("ids").dtype.has_value());
  EXPECT_EQ(f.data("ids").size(), 4u);
  expect_error<SafetensorsError>([&] { f.dtype("ids"); }, {path.string(), "tensor ids: dtype I16 is not supported"});
  expect_error<SafetensorsError>([&] { f.to_f32("flags"); }, {"tensor flags: dtype BOOL cannot be read as float32"});
}

TEST(Safetensors, ConvertsHalfAndDoubleToFloat) {
  ScratchDir dir;
  const auto path = dir / "mixed.safetensors";
  // F16 1.0 = 0x3c00, -2.0 = 0xc000; BF16 1.5 = 0x3fc0; F64 0.1.
  std::string data("\x00\x3c\x00\xc0\xc0\x3f", 6);
  const double d = 0.1;
  data += std::string(reinterpret_cast<const char*>(&d), 8);
  write_bytes(path, raw_safetensors(R"({"h":{"dtype":"F16","shape":[2],"data_offsets":[0,4]},)"
                                    R"("b":{"dtype":"BF16","shape":[1],"data_offsets":[4,6]},)"
                                    R"("d":{"dtype":"F64","shape":[1],"data_offsets":[6,14]}})",
                                    data));
  SafetensorsFile f(path);
  EXPECT_EQ(f.to_f32("h"), (std::vector<float>{1.f, -2.f}));
  EXPECT_EQ(f.to_f32("b"), (std::vector<float>{1.5f}));
  EXPECT_EQ(f.to_f32("d"), (std::vector<float>{0.1f}));  // data offset 6: unaligned double, still read
  std::vector<float> wrong(3);
  expect_error<SafetensorsError>([&] { f.read_f32("h", wrong); }, {"tensor h: read_f32 into 3 floats, tensor has 2"});
}

TEST(Safetensors, EmptyTensorsAndHeaderPaddingAreFine) {
  ScratchDir dir;
  const auto path = dir / "empty.safetensors";
  write_bytes(path, raw_safetensors(R"({"e":{"dtype":"F32","shape":[0,3],"data_offsets":[0,0]},)"
                                    R"("s":{"dtype":"I64","shape":[],"data_offsets":[0,8]}}   )",
                                    std::string(8, '\0')));
  SafetensorsFile f(path);
  EXPECT_EQ(f.names(), (std::vector<std::string>{"e", "s"}));
  EXPECT_EQ(f.info("e").numel(), 0);
  EXPECT_EQ(f.info("s").numel(), 1);  // a scalar
}

// tools/fuzz.sh's finding (UBSan): an empty F32 tensor was copied with memcpy from/to a null
// buffer, which is undefined even for zero bytes.
TEST(Safetensors, AnEmptyTensorReadsAsNoFloats) {
  ScratchDir dir;
  const auto path = dir / "empty.safetensors";
  write_bytes(path, raw_safetensors(R"({"e":{"dtype":"F32","shape":[0,3],"data_offsets":[0,0]}})", ""));
  SafetensorsFile f(path);
  EXPECT_TRUE(f.to_f32("e").empty());
  float none[1];
  f.read_f32("e", std::span<float>(none, 0));
}

// view(): bytes in memory get the checks a file gets, with the label in place of the path.
TEST(Safetensors, AViewOfBytesInMemoryIsCheckedAndReadLikeAFile) {
  const std::string good = raw_safetensors(kGoodHeader, four_floats());
  const auto f = SafetensorsFile::view("in-memory.safetensors", std::as_bytes(std::span(good)));
  EXPECT_EQ(f.names(), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(f.to_f32("b"), (std::vector<float>{3.5f, 0.25f}));
  EXPECT_EQ(f.data("a").data(), reinterpret_cast<const std::byte*>(good.data()) + 8 + kGoodHeader.size());
  f.drop_pages("a");  // a no-op on memory it did not map (MADV_DONTNEED would zero it)
  EXPECT_EQ(f.to_f32("a"), (std::vector<float>{1.f, -2.f}));
  const std::string bad = good.substr(0, good.size() - 4);
  expect_error<SafetensorsError>(
      [&] { SafetensorsFile::view("in-memory.safetensors", std::as_bytes(std::span(bad))); },
      {"in-memory.safetensors: tensor b: data_offsets [8,16] exceed the data section of 12 bytes"});
  expect_error<SafetensorsError>([] { SafetensorsFile::view("short", {}); }, {"short: file is 0 bytes"});
}

TEST(Safetensors, MovedFromFileKeepsTheMapping) {
  ScratchDir dir;
  const auto path = dir / "ok.safetensors";
  write_bytes(path, raw_safetensors(kGoodHeader, four_floats()));
  SafetensorsFile a(path);
  SafetensorsFile b = std::move(a);
  EXPECT_EQ(b.to_f32("a"), (std::vector<float>{1.f, -2.f}));
}

}  // namespace
}  // namespace vge::io
