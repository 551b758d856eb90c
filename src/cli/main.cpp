// vggt-edge: VGGT 3D reconstruction on Vulkan compute.
// Exit codes: 0 success, 1 runtime error (bad input, device failure), 2 usage error.
#include <cstdio>
#include <exception>

#include "cli/commands.h"
#include "runtime/vk_check.h"
#include "vggt_edge/version.h"

int main(int argc, char** argv) {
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
