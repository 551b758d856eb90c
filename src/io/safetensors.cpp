#include "io/safetensors.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "io/atomic_file.h"  // IoError

namespace vge::io {

// Stored values are little-endian; they are copied as they lie.
static_assert(std::endian::native == std::endian::little, "the safetensors reader assumes a little-endian host");

namespace {

using nlohmann::json;

struct StoredType {
  const char* name;
  size_t size;
  std::optional<DType> dtype;
};

// Every element type the format defines. Those without a DType can be listed and
// mapped but not used by the engine.
constexpr StoredType kStoredTypes[] = {
    {"F32", 4, DType::F32},   {"F16", 2, DType::F16}, {"BF16", 2, DType::BF16}, {"I8", 1, DType::I8},
    {"U8", 1, DType::U8},     {"I32", 4, DType::I32}, {"I64", 8, DType::I64},   {"I16", 2, std::nullopt},
    {"U16", 2, std::nullopt}, {"BOOL", 1, std::nullopt}, {"F64", 8, std::nullopt}, {"U32", 4, std::nullopt},
    {"U64", 8, std::nullopt}, {"F8_E4M3", 1, std::nullopt}, {"F8_E5M2", 1, std::nullopt},
};

const StoredType* find_stored_type(std::string_view name) {
  for (const auto& t : kStoredTypes)
    if (name == t.name) return &t;
  return nullptr;
}

std::string offsets_string(uint64_t begin, uint64_t end) {
  return "[" + std::to_string(begin) + "," + std::to_string(end) + "]";
}

std::string short_file(uint64_t bytes) {
  return "file is " + std::to_string(bytes) +
         " bytes, shorter than the 8-byte header length every safetensors file starts with";
}

uint64_t read_le_u64(const std::byte* p) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | uint64_t(p[i]);
  return v;
}

}  // namespace

SafetensorsFile::SafetensorsFile(std::filesystem::path path) : path_(std::move(path)) {
  const int fd = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw IoError(path_.string() + ": cannot open: " + std::strerror(errno));
  struct stat st{};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    throw IoError(path_.string() + ": cannot stat: " + std::strerror(err));
  }
  const uint64_t file_bytes = uint64_t(st.st_size);
  if (file_bytes < 8) {  // parse_file() says so too; mmap cannot map an empty file
    ::close(fd);
    fail("", short_file(file_bytes));
  }
  void* m = ::mmap(nullptr, file_bytes, PROT_READ, MAP_PRIVATE, fd, 0);
  const int err = errno;
  ::close(fd);  // the mapping keeps the file alive
  if (m == MAP_FAILED) throw IoError(path_.string() + ": cannot map: " + std::strerror(err));
  map_ = static_cast<const std::byte*>(m);
  map_bytes_ = file_bytes;
  owns_map_ = true;
  try {
    parse_file();
  } catch (...) {
    unmap();
    throw;
  }
}

SafetensorsFile SafetensorsFile::view(std::filesystem::path label, std::span<const std::byte> bytes) {
  SafetensorsFile f;
  f.path_ = std::move(label);
  f.map_ = bytes.data();
  f.map_bytes_ = bytes.size();
  f.parse_file();  // at least 8 bytes when it returns: map_ is not null, has_data() holds
  return f;
}

void SafetensorsFile::parse_file() {
  const uint64_t file_bytes = map_bytes_;
  if (file_bytes < 8) fail("", short_file(file_bytes));
  // Any file can be passed as a checkpoint; a text or image file's first bytes read as a
  // huge length, so a length beyond the limit means "not this format", said in those words.
  const uint64_t header_bytes = read_le_u64(map_);
  if (header_bytes > kMaxSafetensorsHeaderBytes)
    fail("", "not a safetensors file (its first 8 bytes give a header length of " + std::to_string(header_bytes) +
                 " bytes, over the " + std::to_string(kMaxSafetensorsHeaderBytes) + "-byte limit)");
  if (header_bytes > file_bytes - 8)
    fail("", "header length " + std::to_string(header_bytes) + " extends past the end of the file (" +
                 std::to_string(file_bytes) + " bytes): truncated, or not a safetensors file");
  data_ = map_ + 8 + header_bytes;
  data_bytes_ = file_bytes - 8 - header_bytes;
  parse_header(std::string_view(reinterpret_cast<const char*>(map_ + 8), header_bytes));
  check_layout();
}

SafetensorsFile SafetensorsFile::header_only(std::filesystem::path label, std::string_view header_json) {
  SafetensorsFile f;
  f.path_ = std::move(label);
  // The data section is as long as the tensors' offsets say: the layout check still runs.
  uint64_t end = 0;
  f.data_bytes_ = UINT64_MAX;
  f.parse_header(header_json);
  for (const auto& t : f.tensors_) end = std::max(end, t.end);
  f.data_bytes_ = end;
  f.check_layout();
  return f;
}

SafetensorsFile::~SafetensorsFile() { unmap(); }

SafetensorsFile::SafetensorsFile(SafetensorsFile&& o) noexcept { *this = std::move(o); }

SafetensorsFile& SafetensorsFile::operator=(SafetensorsFile&& o) noexcept {
  if (this != &o) {
    unmap();
    path_ = std::move(o.path_);
    map_ = std::exchange(o.map_, nullptr);
    map_bytes_ = std::exchange(o.map_bytes_, 0);
    owns_map_ = std::exchange(o.owns_map_, false);
    data_ = std::exchange(o.data_, nullptr);
    data_bytes_ = std::exchange(o.data_bytes_, 0);
    tensors_ = std::move(o.tensors_);
    names_ = std::move(o.names_);
    index_ = std::move(o.index_);
    metadata_ = std::move(o.metadata_);
  }
  return *this;
}

void SafetensorsFile::unmap() {
  if (map_ && owns_map_) ::munmap(const_cast<std::byte*>(map_), map_bytes_);
  map_ = nullptr;
  map_bytes_ = 0;
  owns_map_ = false;
}

void SafetensorsFile::fail(std::string_view tensor, const std::string& what) const {
  std::string msg = path_.string() + ": ";
  if (!tensor.empty()) msg += "tensor " + std::string(tensor) + ": ";
  throw SafetensorsError(msg + what);
}

void SafetensorsFile::parse_header(std::string_view header) {
  // The format requires the header to be a JSON object; say so rather than quote a parser.
  const size_t first = header.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos || header[first] != '{')
    fail("", "not a safetensors file (its header is not a JSON object: " + std::to_string(header.size()) +
                 " bytes after the 8-byte length)");

  // nlohmann keeps the last of duplicate keys silently; a duplicate tensor name
  // would hide a tensor, so track the keys of every object while parsing.
  std::vector<std::set<std::string>> open_objects;
  std::string duplicate;
  auto on_event = [&](int, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::object_start) open_objects.emplace_back();
    else if (event == json::parse_event_t::object_end) open_objects.pop_back();
    else if (event == json::parse_event_t::key && !open_objects.empty() &&
             !open_objects.back().insert(parsed.get<std::string>()).second && duplicate.empty())
      duplicate = parsed.get<std::string>();
    return true;
  };
  json root;
  try {
    root = json::parse(header.begin(), header.end(), on_event);
  } catch (const json::exception& e) {
    fail("", std::string("header is not valid JSON: ") + e.what());
  }
  if (!duplicate.empty()) fail(duplicate, "appears twice in the header (duplicate key)");
  if (!root.is_object()) fail("", "header is not a JSON object");

  for (const auto& [name, entry] : root.items()) {
    if (name == "__metadata__") {
      if (!entry.is_object()) fail("", "__metadata__ is not a JSON object of strings");
      for (const auto& [k, v] : entry.items()) {
        if (!v.is_string()) fail("", "__metadata__." + k + " is not a string");
        metadata_[k] = v.get<std::string>();
      }
      continue;
    }
    if (name.empty()) fail("", "a tensor has an empty name");
    if (!entry.is_object()) fail(name, "header entry is not an object");
    for (const auto& [k, v] : entry.items())
      if (k != "dtype" && k != "shape" && k != "data_offsets") fail(name, "unexpected key '" + k + "'");

    TensorInfo t;
    t.name = name;
    const auto dt = entry.find("dtype");
    if (dt == entry.end() || !dt->is_string()) fail(name, "missing or non-string 'dtype'");
    t.dtype_name = dt->get<std::string>();
    const StoredType* stored = find_stored_type(t.dtype_name);
    if (!stored) fail(name, "unknown dtype '" + t.dtype_name + "'");
    t.element_size = stored->size;
    t.dtype = stored->dtype;

    const auto sh = entry.find("shape");
    if (sh == entry.end() || !sh->is_array()) fail(name, "missing or non-array 'shape'");
    uint64_t count = 1;
    bool overflow = false;
    for (const auto& d : *sh) {
      if (!d.is_number_integer()) fail(name, "shape " + sh->dump() + " has a non-integer dimension");
      if (!d.is_number_unsigned()) fail(name, "shape " + sh->dump() + " has a negative dimension");
      const uint64_t v = d.get<uint64_t>();
      if (v > uint64_t(std::numeric_limits<int64_t>::max())) overflow = true;
      overflow = overflow || __builtin_mul_overflow(count, v, &count);
      t.shape.push_back(int64_t(v));
    }

    const auto off = entry.find("data_offsets");
    if (off == entry.end() || !off->is_array() || off->size() != 2 || !(*off)[0].is_number_unsigned() ||
        !(*off)[1].is_number_unsigned())
      fail(name, "'data_offsets' must be two non-negative integers [begin, end]");
    t.begin = (*off)[0].get<uint64_t>();
    t.end = (*off)[1].get<uint64_t>();
    const std::string offs = "data_offsets " + offsets_string(t.begin, t.end);
    if (t.end < t.begin) fail(name, offs + " end before begin");
    if (t.end > data_bytes_)
      fail(name, offs + " exceed the data section of " + std::to_string(data_bytes_) + " bytes");
    uint64_t need = 0;
    overflow = overflow || __builtin_mul_overflow(count, uint64_t(t.element_size), &need);
    if (overflow) fail(name, "shape " + shape_string(t.shape) + " is too large");
    if (need != t.bytes())
      fail(name, offs + " hold " + std::to_string(t.bytes()) + " bytes but shape " + shape_string(t.shape) +
                     " of " + t.dtype_name + " needs " + std::to_string(need));
    tensors_.push_back(std::move(t));
  }
}

void SafetensorsFile::check_layout() {
  // File order = the order the bytes lie in; an empty tensor sorts before one starting where it sits.
  std::sort(tensors_.begin(), tensors_.end(), [](const TensorInfo& a, const TensorInfo& b) {
    return std::tie(a.begin, a.end, a.name) < std::tie(b.begin, b.end, b.name);
  });
  uint64_t covered = 0;
  const TensorInfo* last = nullptr;
  for (const auto& t : tensors_) {
    if (t.begin < covered)
      fail(t.name, "data_offsets " + offsets_string(t.begin, t.end) + " overlap tensor " + last->name + " " +
                       offsets_string(last->begin, last->end));
    if (t.begin > covered)
      fail(t.name, "data_offsets " + offsets_string(t.begin, t.end) + " leave bytes [" + std::to_string(covered) +
                       "," + std::to_string(t.begin) + ") of the data section unused (the format forbids holes)");
    covered = t.end;
    last = &t;
  }
  if (covered != data_bytes_)
    fail("", "the data section has " + std::to_string(data_bytes_) + " bytes but the tensors cover " +
                 std::to_string(covered) + " (trailing bytes after the last tensor)");
  names_.reserve(tensors_.size());
  for (size_t i = 0; i < tensors_.size(); ++i) {
    names_.push_back(tensors_[i].name);
    index_.emplace(tensors_[i].name, i);
  }
}

const TensorInfo* SafetensorsFile::find(std::string_view name) const {
  const auto it = index_.find(std::string(name));
  return it == index_.end() ? nullptr : &tensors_[it->second];
}

const TensorInfo& SafetensorsFile::info(std::string_view name) const {
  const TensorInfo* t = find(name);
  if (!t) fail(name, "not in the file (" + std::to_string(tensors_.size()) + " tensors)");
  return *t;
}

DType SafetensorsFile::dtype(std::string_view name) const {
  const TensorInfo& t = info(name);
  if (!t.dtype) fail(name, "dtype " + t.dtype_name + " is not supported (F32, F16, BF16, I8, U8, I32, I64 are)");
  return *t.dtype;
}

std::span<const std::byte> SafetensorsFile::data(std::string_view name) const {
  const TensorInfo& t = info(name);
  if (!has_data()) fail(name, "this checkpoint holds shapes only (no data): it can be recorded memory-only, not run");
  return {data_ + t.begin, size_t(t.bytes())};
}

void SafetensorsFile::drop_pages(std::string_view name) const {
  const TensorInfo& t = info(name);
  // Only pages this object mapped: MADV_DONTNEED on a view's (anonymous) memory would zero it.
  if (t.bytes() == 0 || !has_data() || !owns_map_) return;
  // Whole pages covering the tensor: a neighbour's page dropped too is only re-read
  // from the file (the mapping is private and never written).
  const uintptr_t page = uintptr_t(::sysconf(_SC_PAGESIZE));
  const uintptr_t first = uintptr_t(data_ + t.begin) / page * page;
  const uintptr_t last = (uintptr_t(data_ + t.end) + page - 1) / page * page;
  ::madvise(reinterpret_cast<void*>(first), last - first, MADV_DONTNEED);  // advice: failure is harmless
}

std::vector<float> SafetensorsFile::to_f32(std::string_view name) const {
  std::vector<float> out(size_t(info(name).numel()));
  read_f32(name, out);
  return out;
}

void SafetensorsFile::read_f32(std::string_view name, std::span<float> out) const {
  const TensorInfo& t = info(name);
  if (out.size() != size_t(t.numel()))
    fail(name, "read_f32 into " + std::to_string(out.size()) + " floats, tensor has " + std::to_string(t.numel()));
  if (!has_data()) {  // shapes only: zeros (the few host-side tensors of a memory-only run)
    std::fill(out.begin(), out.end(), 0.f);
    return;
  }
  if (!convert_to_f32(t.dtype_name, data_ + t.begin, out.size(), out.data()))
    fail(name, "dtype " + t.dtype_name + " cannot be read as float32 (F32, F16, BF16, F64 can)");
}

bool convert_to_f32(std::string_view dtype_name, const std::byte* src, size_t count, float* dst) {
  // memcpy per element: the data section need not be aligned for the element type.
  if (dtype_name == "F32") {
    if (count) std::memcpy(dst, src, count * 4);  // an empty tensor's buffer may be null: memcpy's UB
  } else if (dtype_name == "F16" || dtype_name == "BF16") {
    const bool half = dtype_name == "F16";
    for (size_t i = 0; i < count; ++i) {
      uint16_t h;
      std::memcpy(&h, src + 2 * i, 2);
      dst[i] = half ? f16_to_f32(h) : bf16_to_f32(h);
    }
  } else if (dtype_name == "F64") {
    for (size_t i = 0; i < count; ++i) {
      double d;
      std::memcpy(&d, src + 8 * i, 8);
      dst[i] = float(d);
    }
  } else {
    return false;
  }
  return true;
}

}  // namespace vge::io
