#pragma once
// Each subcommand of `vggt-edge` registers itself on the app; main() runs the
// one the user named. Subcommands throw vge::Error for user-facing failures.
#include <CLI/CLI.hpp>

namespace vge::cli {

void add_info_command(CLI::App& app);
void add_bench_command(CLI::App& app);
void add_selfcheck_command(CLI::App& app);
// --- evaluation issue ---
// --- selection issue ---
// --- model issue ---

}  // namespace vge::cli
