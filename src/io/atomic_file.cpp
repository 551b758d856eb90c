#include "io/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "io/output_rule.h"

namespace vge::io {

namespace {
std::string errno_text() { return std::strerror(errno); }
}  // namespace

AtomicFile::AtomicFile(std::filesystem::path path, bool overwrite) : path_(std::move(path)), overwrite_(overwrite) {
  check_output(path_, overwrite_);
  remove_stale_debris(path_, ".tmp-");
  tmp_ = path_;
  tmp_ += ".tmp-" + std::to_string(::getpid());
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw IoError(path_.string() + ": cannot create: " + errno_text());
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_) ::unlink(tmp_.c_str());
}

void AtomicFile::write(const void* data, size_t bytes) {
  const auto* p = static_cast<const char*>(data);
  while (bytes > 0) {
    ssize_t n = ::write(fd_, p, bytes);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw IoError(path_.string() + ": write failed: " + errno_text());
    }
    p += n;
    bytes -= size_t(n);
  }
}

void AtomicFile::commit() {
  check_output(path_, overwrite_);
  if (::fsync(fd_) != 0) throw IoError(path_.string() + ": fsync failed: " + errno_text());
  if (::close(fd_) != 0) {
    fd_ = -1;
    throw IoError(path_.string() + ": close failed: " + errno_text());
  }
  fd_ = -1;
  if (::rename(tmp_.c_str(), path_.c_str()) != 0)
    throw IoError(path_.string() + ": rename into place failed: " + errno_text());
  committed_ = true;
}

void write_file_atomic(const std::filesystem::path& path, std::string_view contents, bool overwrite) {
  AtomicFile f(path, overwrite);
  f.write(contents);
  f.commit();
}

}  // namespace vge::io
