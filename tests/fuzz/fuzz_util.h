#pragma once
// What the fuzz targets (tests/fuzz/fuzz_*.cpp, run by tools/fuzz.sh) share: the input as
// text or bytes, a scratch folder for the readers that take only a path, and inputs that
// stand for several files at once.
//
// The contract every target checks: a parser given any bytes either returns or throws
// vge::Error (whose message names the file). Targets catch only vge::Error, so any other
// exception (std::out_of_range from a substr, std::invalid_argument from a stoll, ...)
// escapes to libFuzzer and is reported as a crash, like ASan's and UBSan's findings.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "vggt_edge/error.h"

namespace vge::fuzz {

// VGE_FUZZ_VERBOSE=1: print why each input was rejected (to check seeds, or read a finding).
inline void rejected(const vge::Error& e) {
  static const bool verbose = std::getenv("VGE_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "rejected: %s\n", e.what());
}

inline void accepted() {
  static const bool verbose = std::getenv("VGE_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "accepted\n");
}

inline std::string_view as_text(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

inline std::span<const std::byte> as_bytes(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const std::byte*>(data), size};
}

// A folder of this process's own under $TMPDIR (tools/fuzz.sh points it at its scratch
// folder), made on first use and removed at a normal exit.
class ScratchDir {
 public:
  ScratchDir() {
    const char* tmp = std::getenv("TMPDIR");
    std::string templ = std::string(tmp && *tmp ? tmp : "/tmp") + "/vge-fuzz-XXXXXX";
    if (!::mkdtemp(templ.data())) std::abort();  // no scratch space: nothing can be fuzzed
    path_ = templ;
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline const std::filesystem::path& scratch_dir() {
  static const ScratchDir dir;
  return dir.path();
}

inline void write_file(const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  if (!out) std::abort();  // a full scratch disk is not a finding of the parser
}

inline void remove_file(const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::remove(path, ec);
}

// One input standing for several files: the parts between lines "===" (the separator is
// "\n===\n"). Fewer parts than files means the later files are absent; the last part
// keeps any further separators.
inline constexpr std::string_view kPartSeparator = "\n===\n";

inline std::vector<std::string_view> split_parts(std::string_view input, size_t max_parts) {
  std::vector<std::string_view> parts;
  while (parts.size() + 1 < max_parts) {
    const size_t at = input.find(kPartSeparator);
    if (at == std::string_view::npos) break;
    parts.push_back(input.substr(0, at + 1));  // each file keeps its last newline
    input.remove_prefix(at + kPartSeparator.size());
  }
  parts.push_back(input);
  return parts;
}

// Writes part i to files[i] in `dir` and removes the files with no part (left from the last input).
inline void write_parts(const std::filesystem::path& dir, std::string_view input,
                        const std::vector<std::string>& files) {
  const auto parts = split_parts(input, files.size());
  for (size_t i = 0; i < files.size(); ++i) {
    if (i < parts.size()) write_file(dir / files[i], parts[i]);
    else remove_file(dir / files[i]);
  }
}

}  // namespace vge::fuzz
