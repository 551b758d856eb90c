#pragma once
// Atomic output files: everything a user gets is written to "<path>.tmp-<pid>"
// and renamed over <path> only when complete, so a crash or a full disk never
// leaves a half-written file that looks finished. Which paths may be written is
// io/output_rule.h's rule: an existing file only with overwrite, an input never.
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include "vggt_edge/error.h"

namespace vge::io {

// File-system failures (exists, cannot create, write/rename failed), path first.
class IoError : public Error {
 public:
  using Error::Error;
};

class AtomicFile {
 public:
  // Throws IoError when the output rule refuses `path` or the temp file cannot be created.
  // Removes the temp files of killed earlier runs for the same path (io::remove_stale_debris).
  explicit AtomicFile(std::filesystem::path path, bool overwrite = false);
  ~AtomicFile();  // not committed: the temp file is removed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, size_t bytes);
  void write(std::string_view text) { write(text.data(), text.size()); }
  // Flush, fsync, rename into place (the rule checked again: inputs read since). Any
  // failure throws IoError naming the file.
  void commit();

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_, tmp_;
  int fd_ = -1;
  bool overwrite_ = false, committed_ = false;
};

// Whole-file convenience.
void write_file_atomic(const std::filesystem::path& path, std::string_view contents, bool overwrite = false);

}  // namespace vge::io
