#pragma once
// The one rule for every path a command writes, so nothing a user had is lost:
//  - an existing file or folder is refused unless the user asked (--overwrite);
//  - an input of this run is never written over, even with --overwrite. "Same input" is
//    the same file on disk (device + inode), so another spelling of the path, a symlink or
//    a hard link is caught too; a folder input also protects everything inside it.
// AtomicFile and StagedOutputDir apply it; commands note their inputs as they parse them.
#include <filesystem>
#include <string>
#include <vector>

namespace vge::io {

// Records a file or folder this run reads. Paths that do not exist are ignored.
void note_input(const std::filesystem::path& path);
void forget_inputs();  // tests only: one process runs many "runs"

// Throws IoError when writing `out` (a file, or a folder that would be replaced as a
// whole) breaks the rule above. `what` names the option in messages ("--aligned-out").
void check_output(const std::filesystem::path& out, bool overwrite, const std::string& what = "");

// Debris of runs that were killed (power loss, SIGKILL): "<name><tag><pid>" next to `path`,
// for tag ".tmp-" (AtomicFile) or ".partial-" (StagedOutputDir), whose process is gone and
// which belongs to this user. Removes them and returns what it removed.
std::vector<std::filesystem::path> remove_stale_debris(const std::filesystem::path& path, const std::string& tag);

}  // namespace vge::io
