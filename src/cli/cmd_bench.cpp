// `vggt-edge bench <op> ... [--json]`: median speed of a Vulkan kernel and, in the
// same run, of a CPU reference on all cores (Eigen), with their ratio. Speed is
// measured here, never in unit tests. Each op's bench lives in bench_<op>.cpp.
#include "cli/bench_util.h"
#include "cli/commands.h"

namespace vge::cli {

void add_bench_command(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "Benchmark kernels against a CPU reference");
  bench->require_subcommand(1);
  add_bench_gemm(bench);
  add_bench_attention(bench);
  add_bench_conv(bench);
  add_bench_model(bench);
  add_bench_embed(bench);
  add_bench_kcenter(bench);
}

}  // namespace vge::cli
