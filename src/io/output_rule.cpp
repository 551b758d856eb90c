#include "io/output_rule.h"

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <mutex>

#include "io/atomic_file.h"

namespace vge::io {

namespace fs = std::filesystem;

namespace {

struct NotedInput {
  dev_t dev;
  ino_t ino;
  bool is_folder;
  fs::path path;  // canonical
};

std::mutex g_mutex;
std::vector<NotedInput> g_inputs;

bool same_file(const struct stat& a, const NotedInput& b) { return a.st_dev == b.dev && a.st_ino == b.ino; }

// Is `p` (canonical) inside folder `dir` (canonical)?
bool inside(const fs::path& p, const fs::path& dir) {
  auto d = dir.begin(), q = p.begin();
  for (; d != dir.end(); ++d, ++q)
    if (q == p.end() || *q != *d) return false;
  return true;
}

}  // namespace

void note_input(const fs::path& path) {
  if (path.empty()) return;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return;
  std::error_code ec;
  fs::path canonical = fs::canonical(path, ec);
  if (ec) canonical = fs::absolute(path).lexically_normal();
  std::lock_guard<std::mutex> lock(g_mutex);
  g_inputs.push_back({st.st_dev, st.st_ino, S_ISDIR(st.st_mode), canonical});
}

void forget_inputs() {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_inputs.clear();
}

void check_output(const fs::path& out, bool overwrite, const std::string& what) {
  const std::string name = (what.empty() ? "" : what + " ") + out.string();
  struct stat st {};
  if (::lstat(out.c_str(), &st) != 0) {
    if (errno == ENOENT) return;  // a new path: nothing to lose
    throw IoError(name + ": cannot check it: " + std::strerror(errno));
  }
  {
    // Follow a symlink to what it names: writing "through" it would replace the target.
    struct stat target {};
    const bool resolves = ::stat(out.c_str(), &target) == 0;
    std::error_code ec;
    fs::path canonical = fs::weakly_canonical(out, ec);
    if (canonical.filename().empty()) canonical = canonical.parent_path();  // "out/" -> "out"
    std::lock_guard<std::mutex> lock(g_mutex);
    for (const auto& in : g_inputs) {
      // Only inputs still where they were read: a deleted input's inode may be reused by a new
      // file (a later test's scratch folder in one process, or a file made during the run).
      struct stat now {};
      if (::stat(in.path.c_str(), &now) != 0 || !same_file(now, in) || S_ISDIR(now.st_mode) != in.is_folder) continue;
      const bool is_input = same_file(st, in) || (resolves && same_file(target, in));
      const bool in_or_holds = !ec && ((in.is_folder && inside(canonical, in.path)) ||
                                       (S_ISDIR(st.st_mode) && inside(in.path, canonical)));
      if (is_input || in_or_holds)
        throw IoError(name + ": is " + (is_input ? "" : "in or holds ") +
                      "an input of this run (" + in.path.string() +
                      "); refusing to write over it, even with --overwrite. Choose another output path");
    }
  }
  if (!overwrite) throw IoError(name + ": already exists (pass --overwrite to replace it)");
}

std::vector<fs::path> remove_stale_debris(const fs::path& path, const std::string& tag) {
  std::vector<fs::path> removed;
  const fs::path parent = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  const std::string prefix = path.filename().string() + tag;
  std::error_code ec;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string entry = it->path().filename().string();
    if (entry.size() <= prefix.size() || entry.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = entry.substr(prefix.size());
    if (digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 9) continue;
    const pid_t pid = pid_t(std::stol(digits));
    if (pid == ::getpid() || pid <= 0) continue;
    if (::kill(pid, 0) == 0 || errno != ESRCH) continue;  // alive (or not ours to ask about): leave it
    struct stat st {};
    if (::lstat(it->path().c_str(), &st) != 0 || st.st_uid != ::getuid()) continue;
    std::error_code rm;
    fs::remove_all(it->path(), rm);
    if (!rm) removed.push_back(it->path());
  }
  return removed;
}

}  // namespace vge::io
