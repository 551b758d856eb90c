// SIGINT / SIGTERM sent to a real child process mid-run (cli/stop_signals.h): the run stops
// at its next safe point, removes its partial outputs, says so in one line and exits
// 128 + signal. The signal is sent the moment the partial output appears on disk, so the
// run is certainly in progress.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "cli/reconstruct_test_util.h"

extern char** environ;

namespace vge::test {
namespace {

namespace fs = std::filesystem;

struct Interrupted {
  int rc = -1;
  bool sent = false;  // the partial output appeared and the signal went out
  std::string err;
};

// Starts `argv` with stderr to a file, waits until `partial` exists, sends `signal`, waits.
Interrupted run_and_interrupt(const ScratchDir& tmp, std::vector<std::string> argv, const fs::path& partial,
                              int signal) {
  const std::string err_path = (tmp / "stderr.txt").string();
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> args;
  for (auto& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  pid_t pid = 0;
  Interrupted r;
  if (posix_spawn(&pid, args[0], &fa, nullptr, args.data(), environ) != 0) {
    ADD_FAILURE() << "cannot start " << argv[0];
    return r;
  }
  posix_spawn_file_actions_destroy(&fa);
  // `partial` names the pid: "<out>.partial-<pid>" / "<out>.tmp-<pid>".
  const fs::path watched = partial.string() + std::to_string(pid);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  int status = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (fs::exists(watched)) {
      r.sent = ::kill(pid, signal) == 0;
      break;
    }
    if (::waitpid(pid, &status, WNOHANG) == pid) {  // finished before anything appeared
      r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      r.err = slurp(err_path);
      return r;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (!r.sent) ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.err = slurp(err_path);
  return r;
}

// Nothing named after `stem` (a partial folder, a temp file) is left in `folder`.
void expect_no_debris(const fs::path& folder, const std::string& stem) {
  for (const auto& e : fs::directory_iterator(folder))
    EXPECT_EQ(e.path().filename().string().rfind(stem, 0), std::string::npos) << "left behind: " << e.path();
}

// What every clean stop shows: the signal went out mid-run, the exit code is 128 + signal, the
// one-line message names what was interrupted, and neither the output nor debris is left.
void expect_clean_stop(const Interrupted& r, int rc, const std::string& message, const fs::path& out) {
  ASSERT_TRUE(r.sent) << "the run ended (rc " << r.rc << ") before its partial output appeared:\n" << r.err;
  EXPECT_EQ(r.rc, rc) << r.err;
  EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  expect_no_debris(out.parent_path(), out.stem().string());
}

TEST(Interrupt, SigintDuringReconstructRemovesThePartialFolderAndExits130) {
  ScratchDir tmp;
  fs::create_directories(tmp / "work");
  const fs::path out = tmp / "work" / "out";
  const auto r = run_and_interrupt(tmp,
                                   {VGE_CLI, "reconstruct", kFrames.string(), "--weights",
                                    (kTinyDir / "weights.safetensors").string(), "--config",
                                    (kTinyDir / "config.json").string(), "--target-size", "56", "--frames", "3",
                                    "--out", out.string()},
                                   out.string() + ".partial-", SIGINT);
  expect_clean_stop(r, 130, "vggt-edge: interrupted by SIGINT during ", out);
  EXPECT_NE(r.err.find("stopping at the next safe point"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("partial outputs were removed"), std::string::npos) << r.err;
}

TEST(Interrupt, SigtermDuringACheckpointWriteRemovesTheTempFileAndExits143) {
  ScratchDir tmp;
  fs::create_directories(tmp / "work");
  const fs::path out = tmp / "work" / "big.safetensors";
  // VGGT-1B's 4.8 GB, generated tensor by tensor: stopped after the first tensors.
  const auto r = run_and_interrupt(tmp, {VGE_RANDOM_CHECKPOINT, "--out", out.string()}, out.string() + ".tmp-", SIGTERM);
  expect_clean_stop(r, 143, "make_random_checkpoint: interrupted by SIGTERM during writing ", out);
}

TEST(Interrupt, ASecondSignalStopsAtOnceAndTheNextRunClearsTheDebris) {
  ScratchDir tmp;
  fs::create_directories(tmp / "work");
  const fs::path out = tmp / "work" / "big.safetensors";
  const std::string stem = out.string() + ".tmp-";
  // Two signals, the second while the run is still on its way to a safe point: the default
  // action (death by the second signal), no time to clean up. Two different signals, sent
  // back to back: the same one twice could merge into one pending signal.
  const std::string script = "'" + std::string(VGE_RANDOM_CHECKPOINT) + "' --out '" + out.string() +
                             "' >/dev/null 2>&1 & pid=$!; while [ ! -e '" + stem + "'$pid ]; do sleep 0.005; done; "
                             "kill -TERM $pid; kill -INT $pid; wait $pid; echo $? > '" +
                             (tmp / "rc.txt").string() + "'";
  {
    std::ofstream sh(tmp / "twice.sh");  // a file: no second layer of shell quoting
    sh << script << "\n";
  }
  ASSERT_EQ(std::system(("sh '" + (tmp / "twice.sh").string() + "'").c_str()), 0);
  const std::string rc = slurp(tmp / "rc.txt");
  EXPECT_TRUE(rc == "130\n" || rc == "143\n") << rc;  // killed by a signal, as a shell reports it
  bool debris = false;
  for (const auto& e : fs::directory_iterator(tmp / "work")) debris |= e.path().filename().string().rfind("big", 0) == 0;
  EXPECT_TRUE(debris) << "a process killed at once cannot clean up";
  // The next run writing the same path removes the dead run's temp file and finishes.
  const std::string next = "'" + std::string(VGE_RANDOM_CHECKPOINT) + "' --config '" +
                           (kTinyDir / "config.json").string() + "' --out '" + out.string() + "' > /dev/null";
  EXPECT_EQ(std::system(next.c_str()), 0);
  for (const auto& e : fs::directory_iterator(tmp / "work"))
    EXPECT_EQ(e.path().filename(), "big.safetensors") << "left behind: " << e.path();
}

}  // namespace
}  // namespace vge::test
