#include "io/staged_output_dir.h"

#include <fcntl.h>
#include <unistd.h>

#include "io/atomic_file.h"
#include "io/output_rule.h"

namespace vge::io {

namespace fs = std::filesystem;

namespace {

fs::path normalised(const fs::path& p) {
  fs::path n = fs::absolute(p).lexically_normal();
  if (n.filename().empty()) n = n.parent_path();  // "out/" -> "out"
  return n;
}

// The renames are durable only once the parent folder's entry is on disk.
void sync_folder(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

StagedOutputDir::StagedOutputDir(fs::path dir, bool overwrite, std::string marker)
    : final_(normalised(dir)), overwrite_(overwrite), marker_(std::move(marker)) {
  if (final_.empty() || final_ == final_.root_path()) throw Error("--out " + dir.string() + ": not a usable output folder");
  check_replaceable();
  std::error_code ec;
  fs::create_directories(final_.parent_path(), ec);
  if (ec) throw IoError(final_.string() + ": cannot create its parent folder: " + ec.message());
  staging_ = final_.parent_path() / (final_.filename().string() + ".partial-" + std::to_string(::getpid()));
  fs::remove_all(staging_, ec);  // a stale one of an earlier process with the same id
  remove_stale_debris(final_, ".partial-");
  if (!fs::create_directory(staging_, ec) || ec)
    throw IoError(final_.string() + ": cannot create the output folder (" + staging_.string() +
                      "): " + (ec ? ec.message() : std::string("already exists")));
}

StagedOutputDir::~StagedOutputDir() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

void StagedOutputDir::check_replaceable() const {
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(final_, ec))) return;
  check_output(final_, overwrite_);
  if (!fs::is_directory(final_, ec) || fs::is_symlink(final_, ec))
    throw Error(final_.string() + ": exists and is not a folder; not replacing it");
  if (fs::is_empty(final_, ec) || fs::exists(final_ / marker_, ec)) return;
  throw Error("refusing to replace " + final_.string() + ": it does not look like a vggt-edge output (no " + marker_ +
              " in it); remove it yourself or choose another --out");
}

std::string StagedOutputDir::explain_failure(const std::string& message) const {
  std::string m = message;
  const std::string from = staging_.string(), to = final_.string();
  for (size_t at = m.find(from); at != std::string::npos; at = m.find(from, at + to.size())) m.replace(at, from.size(), to);
  return m + " (the run stopped; no output folder was left at " + to + ")";
}

void StagedOutputDir::commit() {
  if (committed_) return;
  check_replaceable();  // again: DIR may have appeared while we worked
  std::error_code ec;
  const fs::path old = final_.parent_path() / (final_.filename().string() + ".old-" + std::to_string(::getpid()));
  const bool had_old = fs::exists(final_, ec);
  if (had_old) {
    fs::remove_all(old, ec);
    fs::rename(final_, old, ec);
    if (ec) throw IoError(final_.string() + ": cannot move the old output aside: " + ec.message());
  }
  fs::rename(staging_, final_, ec);
  if (ec) {
    std::error_code ignored;
    if (had_old) fs::rename(old, final_, ignored);  // put the old output back
    throw IoError(final_.string() + ": cannot move the finished output into place: " + ec.message());
  }
  committed_ = true;
  sync_folder(final_.parent_path());
  if (had_old) fs::remove_all(old, ec);
}

}  // namespace vge::io
