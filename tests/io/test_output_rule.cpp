// io/output_rule.h: an existing output needs overwrite, an input of the run is never written
// over (same file on disk, however it is spelled), and debris of killed runs is cleared.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

#include "io/atomic_file.h"
#include "io/output_rule.h"
#include "io/staged_output_dir.h"
#include "io/test_safetensors_util.h"

namespace vge::io {
namespace {

namespace fs = std::filesystem;
using test::ScratchDir;

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A process id that is not running: a child that has exited and been reaped.
pid_t dead_pid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  ::waitpid(pid, nullptr, 0);
  return pid;
}

class OutputRule : public ::testing::Test {
 protected:
  void TearDown() override { forget_inputs(); }
  ScratchDir dir;
};

TEST_F(OutputRule, NewPathIsFineExistingNeedsOverwrite) {
  EXPECT_NO_THROW(check_output(dir / "new.txt", false));
  test::write_bytes(dir / "old.txt", "mine");
  try {
    check_output(dir / "old.txt", false, "--out");
    FAIL() << "an existing file was not refused";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("--out " + (dir / "old.txt").string() + ": already exists (pass --overwrite"),
              std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(check_output(dir / "old.txt", true));
  EXPECT_THROW(write_file_atomic(dir / "old.txt", "theirs"), IoError);  // the default is to refuse
  EXPECT_EQ(read(dir / "old.txt"), "mine");
  write_file_atomic(dir / "old.txt", "theirs", true);
  EXPECT_EQ(read(dir / "old.txt"), "theirs");
}

TEST_F(OutputRule, AnInputIsNeverWrittenOverHoweverItIsSpelled) {
  test::write_bytes(dir / "gt.txt", "ground truth");
  fs::create_directories(dir / "sub");
  note_input(dir / "sub" / ".." / "gt.txt");
  fs::create_symlink(dir / "gt.txt", dir / "link.txt");
  fs::create_hard_link(dir / "gt.txt", dir / "hard.txt");
  for (const fs::path& p : {dir / "gt.txt", dir / "link.txt", dir / "hard.txt", dir / "." / "gt.txt"}) {
    try {
      write_file_atomic(p, "4 lines", true);
      ADD_FAILURE() << p << " was written over";
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find("an input of this run"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("even with --overwrite"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(read(dir / "gt.txt"), "ground truth");
  EXPECT_NO_THROW(write_file_atomic(dir / "other.txt", "x", true));
}

TEST_F(OutputRule, AnInputNotedWhileWritingIsCheckedAtCommit) {
  test::write_bytes(dir / "a.txt", "input");
  AtomicFile f(dir / "a.txt", true);  // not yet an input
  f.write("output");
  note_input(dir / "a.txt");  // read after the output was opened
  EXPECT_THROW(f.commit(), IoError);
  EXPECT_EQ(read(dir / "a.txt"), "input");
}

TEST_F(OutputRule, AnInputDeletedSinceIsNoLongerProtected) {
  // Its inode may be reused by any new file; only the file still at the input's path counts.
  fs::create_directories(dir / "in");
  note_input(dir / "in");
  fs::remove_all(dir / "in");
  test::write_bytes(dir / "in", "a new file where the input was");
  EXPECT_NO_THROW(check_output(dir / "in", true));
}

TEST_F(OutputRule, AFolderInputProtectsWhatIsInItAndWhatHoldsIt) {
  fs::create_directories(dir / "frames");
  test::write_bytes(dir / "frames" / "0001.png", "png");
  note_input(dir / "frames");
  EXPECT_THROW(write_file_atomic(dir / "frames" / "0001.png", "x", true), IoError);  // a frame of the input
  EXPECT_NO_THROW(write_file_atomic(dir / "frames" / "new.json", "x", true));     // a new file beside them
  EXPECT_THROW(check_output(dir / "frames", true), IoError);                        // the input itself
  EXPECT_THROW(check_output(dir.operator/(""), true), IoError);                     // a folder holding it
  // A staged output folder never replaces the input, even when it looks like an earlier output.
  test::write_bytes(dir / "frames" / "report.json", "{}");
  EXPECT_THROW(StagedOutputDir(dir / "frames", true, "report.json"), IoError);
  EXPECT_EQ(read(dir / "frames" / "0001.png"), "png");
}

TEST_F(OutputRule, DebrisOfDeadRunsIsRemovedOfLiveOnesKept) {
  const pid_t dead = dead_pid();
  const fs::path out = dir / "model.safetensors";
  test::write_bytes(fs::path(out.string() + ".tmp-" + std::to_string(dead)), "787 MB of it");
  test::write_bytes(fs::path(out.string() + ".tmp-" + std::to_string(::getppid())), "a live run's");  // alive
  test::write_bytes(dir / "model.safetensors.tmp-notapid", "not ours");
  fs::create_directories(dir / ("out.partial-" + std::to_string(dead)));
  test::write_bytes(dir / ("out.partial-" + std::to_string(dead)) / "points.ply", "ply");

  write_file_atomic(out, "new", false);
  EXPECT_FALSE(fs::exists(out.string() + ".tmp-" + std::to_string(dead)));
  EXPECT_TRUE(fs::exists(out.string() + ".tmp-" + std::to_string(::getppid())));
  EXPECT_TRUE(fs::exists(dir / "model.safetensors.tmp-notapid"));

  {
    StagedOutputDir staged(dir / "out", false, "report.json");
    EXPECT_FALSE(fs::exists(dir / ("out.partial-" + std::to_string(dead))));
  }
  EXPECT_FALSE(fs::exists(dir / "out"));  // not committed: nothing left
}

}  // namespace
}  // namespace vge::io
