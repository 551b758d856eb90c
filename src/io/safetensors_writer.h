#pragma once
// safetensors writer that streams: the header needs every tensor's size up front,
// so the caller declares (name, dtype, shape) for all tensors, the header is written
// at once, and the bytes follow tensor by tensor in declaration order, each in as
// many pieces as the caller likes. Memory stays bounded by the caller's piece size
// (the 5 GB VGGT-1B checkpoint is written this way). The file is an io::AtomicFile:
// it appears under its name only after commit(), complete.
//
// Layout as Python's safetensors writes it: compact JSON header with __metadata__
// first, padded with spaces to a multiple of 8 bytes so the data section starts
// 8-aligned; tensors packed in declaration order without gaps.
#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "io/atomic_file.h"
#include "io/safetensors.h"

namespace vge::io {

struct TensorDecl {
  std::string name;
  DType dtype = DType::F32;
  Shape shape;
};

class SafetensorsWriter {
 public:
  // Checks the declarations (unique non-empty names, non-negative shapes) and writes
  // the header. Throws SafetensorsError naming the file and tensor, IoError on I/O.
  SafetensorsWriter(std::filesystem::path path, std::vector<TensorDecl> tensors, const Metadata& metadata = {},
                    bool overwrite = false);

  // Appends bytes to tensor `name`: the tensor being written, or the next declared
  // one once that is complete. More bytes than the tensor holds is an error.
  void write(std::string_view name, std::span<const std::byte> bytes);
  // Same from float32 values, converted to the declared dtype (F32, F16, BF16; round to nearest even).
  void write_f32(std::string_view name, std::span<const float> values);
  // Throws unless every declared tensor was written completely; then renames into place.
  void commit();

  uint64_t file_bytes() const { return 8 + header_bytes_ + data_bytes_; }

 private:
  [[noreturn]] void fail(std::string_view tensor, const std::string& what) const;
  const TensorDecl& advance_to(std::string_view name, size_t incoming_bytes);

  AtomicFile file_;
  std::vector<TensorDecl> tensors_;
  std::vector<uint64_t> sizes_;  // bytes of each tensor
  uint64_t header_bytes_ = 0, data_bytes_ = 0;
  size_t current_ = 0;         // tensor being written
  uint64_t current_done_ = 0;  // bytes of it written so far
};

// The JSON header the writer puts before the data (tensors packed in declaration order, padded to
// 8 bytes): also what SafetensorsFile::header_only reads back.
std::string safetensors_header(const std::vector<TensorDecl>& tensors, const Metadata& metadata = {});

// A whole small file in one call (tests, outputs): each tensor's bytes complete.
struct TensorBytes {
  std::string name;
  DType dtype = DType::F32;
  Shape shape;
  std::span<const std::byte> bytes;
};
void write_safetensors(const std::filesystem::path& path, std::span<const TensorBytes> tensors,
                       const Metadata& metadata = {}, bool overwrite = false);

}  // namespace vge::io
