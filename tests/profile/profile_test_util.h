#pragma once
// Synthetic dispatch records for the profiler's host-side tests.
#include <string>

#include "runtime/recorder.h"

namespace vge::test {

inline DispatchRecord record(const std::string& op, const std::string& shape, double us, double begin_us = 0,
                             double submit_us = 0, double flops = 0, double bytes = 0) {
  DispatchRecord r;
  r.info = {op, shape, flops, bytes};
  r.gpu_us = us;
  r.gpu_begin_us = begin_us;
  r.gpu_end_us = us < 0 ? -1 : begin_us + us;
  r.host_submit_us = submit_us;
  return r;
}

}  // namespace vge::test
