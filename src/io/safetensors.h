#pragma once
// safetensors reader (the huggingface/safetensors format): an 8-byte little-endian
// header length N, N bytes of JSON
//   {"__metadata__": {str: str}, "<name>": {"dtype": "F32", "shape": [..], "data_offsets": [begin, end]}, ...}
// then the data section, which the offsets index. The file is memory-mapped and the
// whole header is checked at open, so every later access is in bounds: header length
// within the file (and at most 100 MB), a JSON object without duplicate keys, known
// dtypes, non-negative shapes, offsets inside the data section, end - begin equal to
// numel x dtype size, and tensors that neither overlap nor leave holes (the format
// forbids both, as the reference implementation does). Every error names the file
// and the tensor.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "runtime/dtype.h"
#include "vggt_edge/error.h"

namespace vge::io {

// A malformed file or a request it cannot satisfy; the message starts with the path.
class SafetensorsError : public Error {
 public:
  using Error::Error;
};

using Metadata = std::map<std::string, std::string>;

// Header limit: VGGT-1B's header is ~200 KB; anything near this is not a real checkpoint.
inline constexpr uint64_t kMaxSafetensorsHeaderBytes = 100'000'000;

struct TensorInfo {
  std::string name;
  std::string dtype_name;      // as stored: "F32", "BF16", "I16", "F64", ...
  std::optional<DType> dtype;  // empty for types the engine does not compute in (I16, U16, BOOL, F64, ...)
  size_t element_size = 0;
  Shape shape;
  uint64_t begin = 0, end = 0;  // byte range within the data section

  uint64_t bytes() const { return end - begin; }
  int64_t numel() const { return vge::numel(shape); }
};

class SafetensorsFile {
 public:
  // Maps and validates the whole file; throws SafetensorsError (or io::IoError if it cannot be opened).
  explicit SafetensorsFile(std::filesystem::path path);
  // A checkpoint described by its header alone, with no data section: what a config implies
  // (model/shapes_only_checkpoint.h), for memory-only runs without a 5 GB file. Validated as a
  // file's header is; `label` stands in for the path in messages. data() throws; read_f32 and
  // to_f32 give zeros.
  static SafetensorsFile header_only(std::filesystem::path label, std::string_view header_json);
  // A whole file's bytes already in memory (tests, tools/fuzz.sh), checked exactly as a mapped
  // file is. Not copied: `bytes` must outlive the object. `label` stands in for the path.
  static SafetensorsFile view(std::filesystem::path label, std::span<const std::byte> bytes);
  bool has_data() const { return map_ != nullptr; }
  ~SafetensorsFile();
  SafetensorsFile(SafetensorsFile&& other) noexcept;
  SafetensorsFile& operator=(SafetensorsFile&& other) noexcept;
  SafetensorsFile(const SafetensorsFile&) = delete;
  SafetensorsFile& operator=(const SafetensorsFile&) = delete;

  const std::filesystem::path& path() const { return path_; }
  // Tensor names in file order (ascending data offset, i.e. the order the bytes lie in).
  const std::vector<std::string>& names() const { return names_; }
  size_t size() const { return names_.size(); }
  const Metadata& metadata() const { return metadata_; }
  uint64_t data_section_bytes() const { return data_bytes_; }

  const TensorInfo* find(std::string_view name) const;  // nullptr when absent
  bool contains(std::string_view name) const { return find(name) != nullptr; }
  const TensorInfo& info(std::string_view name) const;  // throws when absent
  // The engine's dtype; throws for a tensor stored in a type it does not support.
  DType dtype(std::string_view name) const;

  // Zero-copy: the tensor's bytes inside the mapping, valid while this object lives.
  // Not aligned beyond what the writer chose (Python's safetensors: 8-byte data start).
  std::span<const std::byte> data(std::string_view name) const;

  // The tensor's bytes are no longer needed in memory (e.g. uploaded to the device):
  // the kernel may drop its pages from this process's resident set. A later data()
  // still works; the bytes are read from the file again. Without this, reading the
  // whole 5 GB checkpoint through the mapping shows as 5 GB of RSS (page cache).
  void drop_pages(std::string_view name) const;

  // Values as float32: F32 copied, F16/BF16 widened exactly, F64 rounded to nearest.
  std::vector<float> to_f32(std::string_view name) const;
  // Same into a caller's buffer of exactly numel floats (bounded memory for big tensors).
  void read_f32(std::string_view name, std::span<float> out) const;

 private:
  SafetensorsFile() = default;
  [[noreturn]] void fail(std::string_view tensor, const std::string& what) const;
  void parse_file();  // the length prefix, header and layout of map_[0, map_bytes_)
  void parse_header(std::string_view header);
  void check_layout();
  void unmap();

  std::filesystem::path path_;
  const std::byte* map_ = nullptr;
  size_t map_bytes_ = 0;
  bool owns_map_ = false;  // mmap'd by the constructor (false for view())
  const std::byte* data_ = nullptr;  // start of the data section
  uint64_t data_bytes_ = 0;
  std::vector<TensorInfo> tensors_;  // file order
  std::vector<std::string> names_;
  std::unordered_map<std::string, size_t> index_;
  Metadata metadata_;
};

// Convert `count` stored elements of the named type (F32, F16, BF16, F64) to floats.
// Returns false for other types. `src` need not be aligned.
bool convert_to_f32(std::string_view dtype_name, const std::byte* src, size_t count, float* dst);

}  // namespace vge::io
