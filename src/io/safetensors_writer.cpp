#include "io/safetensors_writer.h"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <unordered_set>

namespace vge::io {

namespace {

uint64_t tensor_bytes(const TensorDecl& t, bool* overflow) {
  uint64_t bytes = dtype_size(t.dtype);
  for (int64_t d : t.shape)
    if (d < 0 || __builtin_mul_overflow(bytes, uint64_t(d), &bytes)) *overflow = true;
  return bytes;
}

// Header order is declaration order: ordered_json keeps insertion order.
std::string make_header(const std::vector<TensorDecl>& tensors, const std::vector<uint64_t>& sizes,
                        const Metadata& metadata) {
  nlohmann::ordered_json h = nlohmann::ordered_json::object();
  if (!metadata.empty()) {
    auto& m = h["__metadata__"] = nlohmann::ordered_json::object();
    for (const auto& [k, v] : metadata) m[k] = v;
  }
  uint64_t offset = 0;
  for (size_t i = 0; i < tensors.size(); ++i) {
    auto& e = h[tensors[i].name];
    e["dtype"] = dtype_name(tensors[i].dtype);
    e["shape"] = tensors[i].shape;
    e["data_offsets"] = {offset, offset + sizes[i]};
    offset += sizes[i];
  }
  std::string text = h.dump();
  text.resize((text.size() + 7) / 8 * 8, ' ');  // 8-aligned data section, as Python's writer pads
  return text;
}

}  // namespace

std::string safetensors_header(const std::vector<TensorDecl>& tensors, const Metadata& metadata) {
  std::vector<uint64_t> sizes;
  for (const auto& t : tensors) {
    bool overflow = false;
    sizes.push_back(tensor_bytes(t, &overflow));
    if (overflow) throw SafetensorsError(t.name + ": shape " + shape_string(t.shape) + " is negative or too large");
  }
  return make_header(tensors, sizes, metadata);
}

SafetensorsWriter::SafetensorsWriter(std::filesystem::path path, std::vector<TensorDecl> tensors,
                                     const Metadata& metadata, bool overwrite)
    : file_(std::move(path), overwrite), tensors_(std::move(tensors)) {
  std::unordered_set<std::string_view> seen;
  for (const auto& t : tensors_) {
    if (t.name.empty()) fail("", "a tensor has an empty name");
    if (t.name == "__metadata__") fail(t.name, "the name is reserved for the metadata map");
    if (!seen.insert(t.name).second) fail(t.name, "declared twice");
    for (int64_t d : t.shape)
      if (d < 0) fail(t.name, "shape " + shape_string(t.shape) + " has a negative dimension");
    bool overflow = false;
    const uint64_t bytes = tensor_bytes(t, &overflow);
    if (overflow) fail(t.name, "shape " + shape_string(t.shape) + " is too large");
    sizes_.push_back(bytes);
    data_bytes_ += bytes;
  }
  const std::string header = make_header(tensors_, sizes_, metadata);
  if (header.size() > kMaxSafetensorsHeaderBytes) fail("", "header of " + std::to_string(header.size()) + " bytes is too large");
  header_bytes_ = header.size();
  uint8_t len[8];
  for (int i = 0; i < 8; ++i) len[i] = uint8_t(header_bytes_ >> (8 * i));  // little-endian u64
  file_.write(len, 8);
  file_.write(header);
}

void SafetensorsWriter::fail(std::string_view tensor, const std::string& what) const {
  std::string msg = file_.path().string() + ": ";
  if (!tensor.empty()) msg += "tensor " + std::string(tensor) + ": ";
  throw SafetensorsError(msg + what);
}

const TensorDecl& SafetensorsWriter::advance_to(std::string_view name, size_t incoming_bytes) {
  // Validate before moving: a failed write leaves the position unchanged.
  size_t target = current_;
  while (target < tensors_.size() && tensors_[target].name != name) ++target;
  if (target == tensors_.size()) {
    const bool declared = std::any_of(tensors_.begin(), tensors_.end(), [&](const auto& t) { return t.name == name; });
    fail(name, declared ? "already written (tensors are written once, in declaration order)" : "not declared");
  }
  for (size_t i = current_; i < target; ++i) {
    const uint64_t done = i == current_ ? current_done_ : 0;
    if (done != sizes_[i])
      fail(name, "written before tensor " + tensors_[i].name + " is complete (" + std::to_string(done) + " of " +
                     std::to_string(sizes_[i]) + " bytes)");
  }
  if (target != current_) {
    current_ = target;
    current_done_ = 0;
  }
  if (current_done_ + incoming_bytes > sizes_[current_])
    fail(name, std::to_string(current_done_ + incoming_bytes) + " bytes written, the tensor holds " +
                   std::to_string(sizes_[current_]) + " (" + dtype_name(tensors_[current_].dtype) + " " +
                   shape_string(tensors_[current_].shape) + ")");
  return tensors_[current_];
}

void SafetensorsWriter::write(std::string_view name, std::span<const std::byte> bytes) {
  advance_to(name, bytes.size());
  file_.write(bytes.data(), bytes.size());
  current_done_ += bytes.size();
}

void SafetensorsWriter::write_f32(std::string_view name, std::span<const float> values) {
  const DType dt = advance_to(name, 0).dtype;
  advance_to(name, values.size() * dtype_size(dt));  // too many values fails before any is written
  if (dt == DType::F32) return write(name, std::as_bytes(values));
  if (dt != DType::F16 && dt != DType::BF16)
    fail(name, std::string("write_f32 converts to F32, F16 or BF16, the tensor is ") + dtype_name(dt));
  // Convert in bounded pieces so a large tensor never needs a second full-size buffer.
  constexpr size_t kPiece = 1 << 16;
  std::vector<uint16_t> buf(std::min(values.size(), kPiece));
  for (size_t first = 0; first < values.size(); first += kPiece) {
    const size_t n = std::min(kPiece, values.size() - first);
    for (size_t i = 0; i < n; ++i)
      buf[i] = dt == DType::F16 ? f32_to_f16(values[first + i]) : f32_to_bf16(values[first + i]);
    write(name, std::as_bytes(std::span<const uint16_t>(buf.data(), n)));
  }
}

void SafetensorsWriter::commit() {
  for (size_t i = current_; i < tensors_.size(); ++i) {
    const uint64_t done = i == current_ ? current_done_ : 0;
    if (done != sizes_[i])
      fail(tensors_[i].name, "incomplete at commit: " + std::to_string(done) + " of " + std::to_string(sizes_[i]) +
                                 " bytes written");
  }
  file_.commit();
}

void write_safetensors(const std::filesystem::path& path, std::span<const TensorBytes> tensors,
                       const Metadata& metadata, bool overwrite) {
  std::vector<TensorDecl> decls;
  for (const auto& t : tensors) decls.push_back({t.name, t.dtype, t.shape});
  SafetensorsWriter w(path, std::move(decls), metadata, overwrite);
  for (const auto& t : tensors) w.write(t.name, t.bytes);
  w.commit();
}

}  // namespace vge::io
