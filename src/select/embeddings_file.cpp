#include "select/embeddings_file.h"

#include <nlohmann/json.hpp>

#include "io/safetensors.h"
#include "io/safetensors_writer.h"

namespace vge::select {

namespace {
constexpr const char* kTensor = "embeddings";
}

void write_embeddings(const std::filesystem::path& path, const Embeddings& e, bool overwrite) {
  validate(e, path.string());
  const io::Metadata meta{{"embedding", e.method}, {"frames", nlohmann::json(e.names).dump()}};
  const io::TensorBytes t{kTensor, DType::F32, {e.n, e.dim}, std::as_bytes(std::span<const float>(e.data))};
  io::write_safetensors(path, std::span<const io::TensorBytes>(&t, 1), meta, overwrite);
}

Embeddings read_embeddings(const std::filesystem::path& path) { return read_embeddings(io::SafetensorsFile(path)); }

Embeddings read_embeddings(const io::SafetensorsFile& file) {
  const std::filesystem::path& path = file.path();
  const io::TensorInfo* info = file.find(kTensor);
  if (!info) throw Error(path.string() + ": no tensor named 'embeddings' (expected F32 [N, D])");
  if (info->shape.size() != 2 || info->shape[1] < 1)
    throw Error(path.string() + ": tensor 'embeddings' has shape " + shape_string(info->shape) + ", expected [N, D]");
  Embeddings e;
  e.n = info->shape[0];
  e.dim = info->shape[1];
  e.data = file.to_f32(kTensor);  // throws for dtypes that are not floating point
  const auto& meta = file.metadata();
  if (auto it = meta.find("embedding"); it != meta.end()) e.method = it->second;
  else e.method = "unknown (no 'embedding' in the file's metadata)";
  if (auto it = meta.find("frames"); it != meta.end()) {
    try {
      e.names = nlohmann::json::parse(it->second).get<std::vector<std::string>>();
    } catch (const nlohmann::json::exception&) {
      throw Error(path.string() + ": metadata 'frames' is not a JSON list of names");
    }
  }
  validate(e, path.string());
  return e;
}

}  // namespace vge::select
