#pragma once
// Every VkResult is checked; failures throw vge::VulkanError naming the call,
// the result and the call site, e.g.
//   "vkAllocateMemory failed: VK_ERROR_OUT_OF_DEVICE_MEMORY (src/runtime/memory.cpp:88)".
#include <vulkan/vulkan.h>

#include <source_location>
#include <stdexcept>
#include <string>

#include "vggt_edge/error.h"

namespace vge {

class VulkanError : public Error {
 public:
  VulkanError(const std::string& what, VkResult result) : Error(what), result_(result) {}
  VkResult result() const { return result_; }

 private:
  VkResult result_;
};

// Device memory exhausted (by the driver or by our own budget check).
class OutOfDeviceMemory : public Error {
 public:
  using Error::Error;
};

// "VK_ERROR_DEVICE_LOST"; an unknown code reads "VkResult(-1000012345)".
std::string vk_result_name(VkResult r);

[[noreturn]] void throw_vk_error(const char* call, VkResult r, std::source_location where);
// For destructors and other places that cannot throw: prints the failure to stderr.
void log_vk_error(const char* call, VkResult r, std::source_location where);

inline void vk_check(VkResult r, const char* call,
                     std::source_location where = std::source_location::current()) {
  if (r != VK_SUCCESS) throw_vk_error(call, r, where);
}

inline void vk_check_nothrow(VkResult r, const char* call,
                             std::source_location where = std::source_location::current()) noexcept {
  if (r != VK_SUCCESS) log_vk_error(call, r, where);
}

}  // namespace vge

#define VGE_VK_CHECK(expr) ::vge::vk_check((expr), #expr)
// In destructors: the failure is logged, not thrown.
#define VGE_VK_CHECK_NOTHROW(expr) ::vge::vk_check_nothrow((expr), #expr)
