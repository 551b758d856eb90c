// safetensors writer: round trips through the reader, streams tensors in pieces,
// refuses out-of-order or incomplete writes, and never leaves a partial file.
#include "io/safetensors_writer.h"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "test_safetensors_util.h"

namespace vge::io {
namespace {

using test::expect_error;
using test::ScratchDir;

template <class T>
std::span<const std::byte> bytes_of(const std::vector<T>& v) {
  return std::as_bytes(std::span<const T>(v));
}

std::string file_contents(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(SafetensorsWriter, RoundTripsEveryDtypeWithMetadata) {
  ScratchDir dir;
  const auto path = dir / "rt.safetensors";
  const std::vector<float> f32 = {1.f, -2.5f, 3e-8f, 65504.f, -0.f, 7.f};
  const std::vector<uint16_t> f16 = {0x3c00, 0x7bff};
  const std::vector<int64_t> i64 = {-1, 1ll << 40};
  const std::vector<int32_t> i32 = {7};
  const std::vector<uint8_t> u8 = {0, 255, 9};
  const std::vector<TensorBytes> tensors = {
      {"z.weight", DType::F32, {2, 3}, bytes_of(f32)},
      {"a.half", DType::F16, {2}, bytes_of(f16)},
      {"ids", DType::I64, {2}, bytes_of(i64)},
      {"scalar", DType::I32, {}, bytes_of(i32)},
      {"bytes", DType::U8, {3}, bytes_of(u8)},
      {"empty", DType::BF16, {0, 4}, {}},
  };
  write_safetensors(path, tensors, {{"fixture", "unit"}, {"format", "pt"}});

  SafetensorsFile f(path);
  EXPECT_EQ(f.metadata(), (Metadata{{"fixture", "unit"}, {"format", "pt"}}));
  // Declaration order is the file order (the empty tensor sorts where it lies: at the end).
  ASSERT_EQ(f.names(), (std::vector<std::string>{"z.weight", "a.half", "ids", "scalar", "bytes", "empty"}));
  for (const auto& t : tensors) {
    SCOPED_TRACE(t.name);
    EXPECT_EQ(f.dtype(t.name), t.dtype);
    EXPECT_EQ(f.info(t.name).shape, t.shape);
    const auto got = f.data(t.name);
    ASSERT_EQ(got.size(), t.bytes.size());
    // memcmp of the empty tensor's null span would be UB (UBSan), even for 0 bytes.
    if (!got.empty()) {
      EXPECT_EQ(std::memcmp(got.data(), t.bytes.data(), got.size()), 0);
    }
  }
  EXPECT_EQ(f.to_f32("z.weight"), f32);
  EXPECT_EQ(f.to_f32("a.half"), (std::vector<float>{1.f, 65504.f}));
}

TEST(SafetensorsWriter, HeaderIsCompactAndPaddedToEightBytes) {
  ScratchDir dir;
  const auto path = dir / "pad.safetensors";
  const std::vector<float> v = {1.f};
  const std::vector<TensorBytes> t = {{"w", DType::F32, {1}, bytes_of(v)}};
  write_safetensors(path, t, {{"k", "v"}});
  const std::string s = file_contents(path);
  uint64_t n = 0;
  std::memcpy(&n, s.data(), 8);
  EXPECT_EQ(n % 8, 0u);
  EXPECT_EQ(s.size(), 8 + n + 4);
  // Metadata first, compact, as Python's safetensors writes it; spaces pad the rest.
  const std::string json = R"({"__metadata__":{"k":"v"},"w":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})";
  EXPECT_EQ(s.substr(8, json.size()), json);
  EXPECT_EQ(s.substr(8 + json.size(), n - json.size()), std::string(n - json.size(), ' '));
}

TEST(SafetensorsWriter, StreamsATensorInPieces) {
  ScratchDir dir;
  const auto path = dir / "stream.safetensors";
  SafetensorsWriter w(path, {{"a", DType::F32, {5}}, {"b", DType::F16, {3}}});
  const std::vector<float> a = {1, 2, 3, 4, 5};
  w.write_f32("a", std::span(a).first(2));
  w.write_f32("a", std::span(a).subspan(2));
  w.write_f32("b", std::vector<float>{0.5f, -1.f, 1e-8f});  // 1e-8 is a half subnormal
  EXPECT_EQ((w.file_bytes() - 8 - 26) % 8, 0u) << "the header is padded to a multiple of 8";
  w.commit();
  SafetensorsFile f(path);
  EXPECT_EQ(f.to_f32("a"), a);
  const auto b = f.to_f32("b");
  EXPECT_EQ(b[0], 0.5f);
  EXPECT_EQ(b[1], -1.f);
  EXPECT_NEAR(b[2], 1e-8f, 3e-8f);  // smallest half subnormal is 6e-8: rounds to 0 or it
  EXPECT_EQ(std::filesystem::file_size(path), w.file_bytes());
}

TEST(SafetensorsWriter, RefusesWritesOutOfOrderOrTooLarge) {
  ScratchDir dir;
  const auto path = dir / "order.safetensors";
  SafetensorsWriter w(path, {{"a", DType::F32, {2}}, {"b", DType::F32, {1}}});
  const std::vector<float> one = {1.f}, three = {1.f, 2.f, 3.f};
  expect_error<SafetensorsError>([&] { w.write_f32("b", one); },
                                 {path.string(), "tensor b: written before tensor a is complete (0 of 8 bytes)"});
  expect_error<SafetensorsError>([&] { w.write_f32("a", three); }, {"tensor a: 12 bytes written, the tensor holds 8"});
  expect_error<SafetensorsError>([&] { w.write_f32("c", one); }, {"tensor c: not declared"});
  w.write_f32("a", std::vector<float>{1.f, 2.f});
  w.write_f32("b", one);
  expect_error<SafetensorsError>([&] { w.write_f32("a", one); }, {"tensor a: already written"});
  w.commit();
  EXPECT_EQ(SafetensorsFile(path).to_f32("a"), (std::vector<float>{1.f, 2.f}));
}

TEST(SafetensorsWriter, IncompleteFileIsNeverCommitted) {
  ScratchDir dir;
  const auto path = dir / "partial.safetensors";
  {
    SafetensorsWriter w(path, {{"a", DType::F32, {2}}, {"b", DType::F32, {2}}});
    w.write_f32("a", std::vector<float>{1.f, 2.f});
    w.write_f32("b", std::vector<float>{1.f});
    expect_error<SafetensorsError>([&] { w.commit(); }, {"tensor b: incomplete at commit: 4 of 8 bytes written"});
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_TRUE(std::filesystem::is_empty(path.parent_path())) << "the temporary file must be removed too";
}

TEST(SafetensorsWriter, RefusesBadDeclarations) {
  ScratchDir dir;
  const auto path = dir / "bad.safetensors";
  expect_error<SafetensorsError>([&] { SafetensorsWriter w(path, {{"a", DType::F32, {1}}, {"a", DType::F32, {1}}}); },
                                 {"tensor a: declared twice"});
  expect_error<SafetensorsError>([&] { SafetensorsWriter w(path, {{"a", DType::F32, {2, -1}}}); },
                                 {"tensor a: shape [2, -1] has a negative dimension"});
  expect_error<SafetensorsError>([&] { SafetensorsWriter w(path, {{"__metadata__", DType::F32, {1}}}); },
                                 {"reserved"});
  expect_error<SafetensorsError>([&] { SafetensorsWriter w(path, {{"", DType::F32, {1}}}); }, {"empty name"});
  SafetensorsWriter w(path, {{"i", DType::I32, {1}}});
  expect_error<SafetensorsError>([&] { w.write_f32("i", std::vector<float>{1.f}); },
                                 {"tensor i: write_f32 converts to F32, F16 or BF16, the tensor is I32"});
}

TEST(SafetensorsWriter, RespectsOverwriteFalse) {
  ScratchDir dir;
  const auto path = dir / "exists.safetensors";
  test::write_bytes(path, "x");
  expect_error<IoError>([&] { SafetensorsWriter w(path, {}, {}, /*overwrite=*/false); }, {"already exists"});
}

}  // namespace
}  // namespace vge::io
