#pragma once
// How the engine waits for the device: every submission (a Recorder::run, a staging copy) goes
// through Context::submit_and_wait, which waits on its fence with a timeout instead of forever,
// so a hung device becomes a DeviceTimeout naming the work instead of a process that never ends.
// Also the test hooks that make a submission fail, to check that error paths leave the recorder
// and the context reusable.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <optional>
#include <string>

#include "runtime/device_caps.h"
#include "vggt_edge/error.h"

namespace vge {

// The device did not signal a fence within the timeout (or was lost): the context refuses
// further submissions, since work it cannot see finish may still use its memory.
class DeviceTimeout : public Error {
 public:
  using Error::Error;
};

// VGGT_EDGE_FENCE_TIMEOUT_S: seconds one submission may take (a decimal number; 0: wait forever);
// none when unset. A malformed value is an Error (read once, when a Context is made).
std::optional<double> fence_timeout_from_environment();

// The default per wait, when VGGT_EDGE_FENCE_TIMEOUT_S is unset. A submission is at most one
// transformer block or head stage: well under a second on a GPU, whose driver watchdog resets a
// stuck queue after 2-10 s anyway, so 10 minutes means hung and never cuts off real work. CPU
// devices (lavapipe) run the same work ~1000x slower — one global-attention block of VGGT-1B over
// 32 frames takes minutes on two cores — so they get an hour.
double default_fence_timeout_s(const DeviceCaps& caps);

// Nanoseconds for vkWaitForFences (UINT64_MAX for 0 = forever).
uint64_t fence_timeout_ns(double seconds);

// Test hooks (Context::inject_for_testing): the next `fail_submits` submissions return
// `submit_result` without reaching the driver; with `time_out_next_wait` the next wait, after
// really waiting, reports VK_TIMEOUT (a hung device without hanging the test).
struct SubmitFaults {
  int fail_submits = 0;
  VkResult submit_result = VK_ERROR_OUT_OF_HOST_MEMORY;
  bool time_out_next_wait = false;
};

}  // namespace vge
