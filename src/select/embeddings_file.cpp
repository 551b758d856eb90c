#include "select/embeddings_file.h"

#include <bit>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "io/atomic_file.h"

namespace vge::select {

namespace {

static_assert(std::endian::native == std::endian::little, "safetensors is little-endian; add byte swaps");

constexpr uint64_t kMaxHeader = 100u << 20;  // the format's own limit on the JSON header

[[noreturn]] void fail(const std::filesystem::path& p, const std::string& what) {
  throw Error(p.string() + ": " + what);
}

}  // namespace

void write_embeddings(const std::filesystem::path& path, const Embeddings& e) {
  validate(e, path.string());
  nlohmann::json header;
  const uint64_t bytes = e.data.size() * sizeof(float);
  header["embeddings"] = {{"dtype", "F32"}, {"shape", {e.n, e.dim}}, {"data_offsets", {0, bytes}}};
  header["__metadata__"] = {{"embedding", e.method}, {"frames", nlohmann::json(e.names).dump()}};
  std::string text = header.dump();
  text.append((8 - text.size() % 8) % 8, ' ');  // pad with spaces so the data starts 8-byte aligned
  const uint64_t n = text.size();
  io::AtomicFile f(path);
  f.write(&n, 8);
  f.write(text);
  if (bytes) f.write(e.data.data(), bytes);
  f.commit();
}

Embeddings read_embeddings(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open");
  in.seekg(0, std::ios::end);
  const uint64_t file_size = uint64_t(in.tellg());
  in.seekg(0);
  uint64_t header_len = 0;
  if (file_size < 8 || !in.read(reinterpret_cast<char*>(&header_len), 8)) fail(path, "not a safetensors file (shorter than 8 bytes)");
  if (header_len > kMaxHeader || header_len > file_size - 8)
    fail(path, "not a safetensors file (header length " + std::to_string(header_len) + " does not fit the file)");
  std::string text(header_len, '\0');
  if (!in.read(text.data(), std::streamsize(header_len))) fail(path, "truncated header");
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& ex) {
    fail(path, std::string("safetensors header is not JSON: ") + ex.what());
  }
  if (!header.is_object() || !header.contains("embeddings"))
    fail(path, "no tensor named 'embeddings' (expected F32 [N, D])");
  const auto& t = header["embeddings"];
  Embeddings e;
  try {
    if (t.at("dtype").get<std::string>() != "F32")
      fail(path, "tensor 'embeddings' is " + t.at("dtype").get<std::string>() + ", expected F32");
    const auto shape = t.at("shape").get<std::vector<int64_t>>();
    if (shape.size() != 2 || shape[0] < 0 || shape[1] < 1)
      fail(path, "tensor 'embeddings' has shape " + t.at("shape").dump() + ", expected [N, D]");
    e.n = shape[0];
    e.dim = shape[1];
    const auto off = t.at("data_offsets").get<std::vector<uint64_t>>();
    const uint64_t bytes = uint64_t(e.n) * uint64_t(e.dim) * 4;
    if (off.size() != 2 || off[1] < off[0] || off[1] - off[0] != bytes)
      fail(path, "tensor 'embeddings' data_offsets " + t.at("data_offsets").dump() + " do not hold " +
                     std::to_string(e.n) + "x" + std::to_string(e.dim) + " F32 values");
    if (8 + header_len + off[1] > file_size)
      fail(path, "truncated: the header promises " + std::to_string(8 + header_len + off[1]) + " bytes, the file has " +
                     std::to_string(file_size));
    e.data.resize(size_t(e.n * e.dim));
    in.seekg(std::streamoff(8 + header_len + off[0]));
    if (bytes && !in.read(reinterpret_cast<char*>(e.data.data()), std::streamsize(bytes))) fail(path, "truncated tensor data");
    if (header.contains("__metadata__")) {
      const auto& m = header["__metadata__"];
      if (m.contains("embedding")) e.method = m["embedding"].get<std::string>();
      if (m.contains("frames")) e.names = nlohmann::json::parse(m["frames"].get<std::string>()).get<std::vector<std::string>>();
    }
  } catch (const nlohmann::json::exception& ex) {
    fail(path, std::string("malformed safetensors header: ") + ex.what());
  }
  if (e.method.empty()) e.method = "unknown (from " + path.filename().string() + ")";
  validate(e, path.string());
  return e;
}

}  // namespace vge::select
