#pragma once
// The programs' answer to Ctrl-C (SIGINT) and SIGTERM: the first asks the run to stop at
// its next safe point (vggt_edge/interrupt.h), so partial outputs are removed as the stack
// unwinds and the program exits 128 + signal (130, 143) with one line saying so. A second
// signal, or no safe point reached within a grace period (a long dispatch), ends the
// process at once the default way; what that leaves (*.tmp-<pid>, *.partial-<pid>) is
// removed by the next run that writes the same path (io::remove_stale_debris).
#include <string>

#include "vggt_edge/interrupt.h"

namespace vge::cli {

// `program` prefixes the notice printed when the first signal arrives.
void install_stop_signals(const char* program);

// 128 + the signal (130 for SIGINT, 143 for SIGTERM), as a shell reports a killed program.
int exit_code_for(const Interrupted& e);

// "vggt-edge: interrupted by SIGINT during aggregator 5/24: ..." (the line printed at exit).
std::string interrupted_message(const char* program, const Interrupted& e);

}  // namespace vge::cli
