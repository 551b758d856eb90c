#pragma once
// An output folder that appears only when complete. Everything is written into a
// sibling "<DIR>.partial-<pid>" and renamed to DIR at the end (one rename: a reader
// sees no DIR or a whole one). A failed run removes its staging folder; a killed
// one leaves it behind under that name, which says it is incomplete.
//
// An existing DIR is refused unless overwrite (io/output_rule.h: never when it is or
// holds an input of the run); even then it is replaced only when it is empty or holds
// `marker` (the file a vggt-edge run writes last), so a mistyped --out cannot wipe an
// unrelated folder. Staging folders of killed earlier runs are removed.
#include <filesystem>
#include <string>

namespace vge::io {

class StagedOutputDir {
 public:
  // Checks DIR and creates the staging folder now, so an unwritable place fails
  // before any work is done. Throws vge::Error / io::IoError naming DIR.
  StagedOutputDir(std::filesystem::path dir, bool overwrite, std::string marker);
  ~StagedOutputDir();  // not committed: the staging folder is removed
  StagedOutputDir(const StagedOutputDir&) = delete;
  StagedOutputDir& operator=(const StagedOutputDir&) = delete;

  const std::filesystem::path& staging() const { return staging_; }  // write here
  const std::filesystem::path& final_path() const { return final_; }

  // Renames the staging folder to DIR (replacing an old DIR when allowed).
  void commit();

  // An error message about a file being written, with the staging folder replaced by
  // DIR (the name the user gave) and a note that nothing was left behind.
  std::string explain_failure(const std::string& message) const;

 private:
  void check_replaceable() const;

  std::filesystem::path final_, staging_;
  bool overwrite_;
  std::string marker_;
  bool committed_ = false;
};

}  // namespace vge::io
