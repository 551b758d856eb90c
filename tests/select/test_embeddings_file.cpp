// Embeddings files: round trip with method and names, and clear errors on bad files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "io/safetensors_writer.h"
#include "select/embeddings_file.h"
#include "select_test_util.h"
#include "vggt_edge/error.h"

namespace vge::test {
namespace {

namespace fs = std::filesystem;

class SelectEmbeddingsFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vge_embfile_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// Error message of f(), or "" if it did not throw vge::Error.
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST_F(SelectEmbeddingsFile, RoundTrip) {
  auto e = random_embeddings(7, 5, 3);
  e.method = "weightfree-test";
  e.names = {"a.png", "b.png", "c d.png", "\"quoted\".png", "e", "f", "g"};
  const fs::path p = dir_ / "e.safetensors";
  select::write_embeddings(p, e);
  const auto r = select::read_embeddings(p);
  EXPECT_EQ(r.n, 7);
  EXPECT_EQ(r.dim, 5);
  EXPECT_EQ(r.data, e.data);
  EXPECT_EQ(r.method, "weightfree-test");
  EXPECT_EQ(r.names, e.names);
  // Without names, and with zero frames.
  select::Embeddings none;
  none.dim = 4;
  none.method = "m";
  select::write_embeddings(dir_ / "empty.safetensors", none);
  EXPECT_EQ(select::read_embeddings(dir_ / "empty.safetensors").n, 0);
}

TEST_F(SelectEmbeddingsFile, BadFilesNameTheProblem) {
  const fs::path garbage = dir_ / "garbage.safetensors";
  std::ofstream(garbage) << "not a safetensors file at all";
  EXPECT_NE(error_of([&] { select::read_embeddings(garbage); }).find(garbage.string()), std::string::npos);
  EXPECT_NE(error_of([&] { select::read_embeddings(dir_ / "missing.safetensors"); }), "");

  const std::vector<float> v(6, 1.f);
  const auto bytes = std::as_bytes(std::span<const float>(v));
  auto write = [&](const std::string& name, Shape shape, DType t, std::span<const std::byte> b) {
    const io::TensorBytes tb{name, t, std::move(shape), b};
    io::write_safetensors(dir_ / "t.safetensors", std::span<const io::TensorBytes>(&tb, 1), {}, /*overwrite=*/true);
    return error_of([&] { select::read_embeddings(dir_ / "t.safetensors"); });
  };
  EXPECT_NE(write("features", {2, 3}, DType::F32, bytes).find("no tensor named 'embeddings'"), std::string::npos);
  EXPECT_NE(write("embeddings", {6}, DType::F32, bytes).find("expected [N, D]"), std::string::npos);
  EXPECT_NE(write("embeddings", {2, 3}, DType::I32, bytes), "");
  const std::vector<float> nan{1.f, NAN, 2.f, 3.f, 4.f, 5.f};
  EXPECT_NE(write("embeddings", {2, 3}, DType::F32, std::as_bytes(std::span<const float>(nan))).find("not finite"),
            std::string::npos);
}

TEST_F(SelectEmbeddingsFile, WriterRejectsInconsistentEmbeddings) {
  select::Embeddings e = random_embeddings(3, 2, 1);
  e.names = {"only one"};
  EXPECT_THROW(select::write_embeddings(dir_ / "x.safetensors", e), Error);
  EXPECT_FALSE(fs::exists(dir_ / "x.safetensors"));
}

}  // namespace
}  // namespace vge::test
