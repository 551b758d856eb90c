// vggt-edge: VGGT 3D reconstruction on Vulkan compute.
// Exit codes: 0 success, 1 runtime error (bad input, device failure, or any Vulkan
// validation message with VGGT_EDGE_VALIDATE=1), 2 usage error.
#include <cstdio>
#include <exception>

#include "cli/commands.h"
#include "runtime/instance.h"
#include "runtime/vk_check.h"
#include "vggt_edge/version.h"

namespace {
// With validation on, any message of any Vulkan instance of the run (leaks at device
// teardown included: every Context is gone by now) makes the run fail, so tests that
// run the program with VGGT_EDGE_VALIDATE=1 catch them from the exit code alone.
int with_validation_check(int rc) {
  if (!vge::validation_requested()) return rc;
  const int n = vge::Instance::process_validation_messages();
  if (n == 0) return rc;
  std::fprintf(stderr, "vggt-edge: error: the Vulkan validation layer reported %d message(s) during this run (printed above)\n", n);
  return rc == 0 ? 1 : rc;
}

int run(int argc, char** argv) {
  CLI::App app{"vggt-edge " VGGT_EDGE_VERSION_STRING
               ": VGGT feed-forward 3D reconstruction on Vulkan compute shaders"};
  app.set_version_flag("--version", VGGT_EDGE_VERSION_STRING);
  app.require_subcommand(1);
  vge::cli::add_info_command(app);
  vge::cli::add_bench_command(app);
  vge::cli::add_selfcheck_command(app);
  // --- evaluation issue ---
  vge::cli::add_eval_command(app);
  vge::cli::add_sweep_command(app);
  // --- selection issue ---
  vge::cli::add_select_command(app);
  // --- model issue ---
  vge::cli::add_infer_command(app);
  // --- quantization issue ---
  vge::cli::add_quantize_command(app);
  // --- profiler issue ---
  vge::cli::add_profile_command(app);
  // --- main job issue ---
  vge::cli::add_reconstruct_command(app);
  vge::cli::add_demo_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  } catch (const vge::Error& e) {
    std::fprintf(stderr, "vggt-edge: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vggt-edge: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
}  // namespace

int main(int argc, char** argv) { return with_validation_check(run(argc, argv)); }
