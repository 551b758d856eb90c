#include "runtime/submit.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace vge {

std::optional<double> fence_timeout_from_environment() {
  const char* v = std::getenv("VGGT_EDGE_FENCE_TIMEOUT_S");
  if (!v || !*v) return std::nullopt;
  char* end = nullptr;
  const double s = std::strtod(v, &end);
  if (end == v || *end != '\0' || !std::isfinite(s) || s < 0)
    throw Error(std::string("VGGT_EDGE_FENCE_TIMEOUT_S=") + v + ": expected seconds (a number >= 0; 0 waits forever)");
  return s;
}

double default_fence_timeout_s(const DeviceCaps& caps) {
  return caps.vk_type == VK_PHYSICAL_DEVICE_TYPE_CPU ? 3600.0 : 600.0;
}

uint64_t fence_timeout_ns(double seconds) {
  if (seconds <= 0 || seconds * 1e9 >= double(std::numeric_limits<uint64_t>::max())) return UINT64_MAX;
  return std::max<uint64_t>(1, uint64_t(seconds * 1e9));
}

}  // namespace vge
