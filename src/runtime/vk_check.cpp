#include "runtime/vk_check.h"

#include <cstdio>
#include <cstring>

namespace vge {

std::string vk_result_name(VkResult r) {
  switch (r) {
#define VGE_CASE(x) \
  case x:           \
    return #x;
    VGE_CASE(VK_SUCCESS)
    VGE_CASE(VK_NOT_READY)
    VGE_CASE(VK_TIMEOUT)
    VGE_CASE(VK_EVENT_SET)
    VGE_CASE(VK_EVENT_RESET)
    VGE_CASE(VK_INCOMPLETE)
    VGE_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    VGE_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    VGE_CASE(VK_ERROR_INITIALIZATION_FAILED)
    VGE_CASE(VK_ERROR_DEVICE_LOST)
    VGE_CASE(VK_ERROR_MEMORY_MAP_FAILED)
    VGE_CASE(VK_ERROR_LAYER_NOT_PRESENT)
    VGE_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    VGE_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    VGE_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    VGE_CASE(VK_ERROR_TOO_MANY_OBJECTS)
    VGE_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
    VGE_CASE(VK_ERROR_FRAGMENTED_POOL)
    VGE_CASE(VK_ERROR_UNKNOWN)
    VGE_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
    VGE_CASE(VK_ERROR_INVALID_EXTERNAL_HANDLE)
    VGE_CASE(VK_ERROR_FRAGMENTATION)
    VGE_CASE(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
    VGE_CASE(VK_PIPELINE_COMPILE_REQUIRED)
    VGE_CASE(VK_ERROR_SURFACE_LOST_KHR)
    VGE_CASE(VK_ERROR_NATIVE_WINDOW_IN_USE_KHR)
    VGE_CASE(VK_SUBOPTIMAL_KHR)
    VGE_CASE(VK_ERROR_OUT_OF_DATE_KHR)
    VGE_CASE(VK_ERROR_INCOMPATIBLE_DISPLAY_KHR)
    VGE_CASE(VK_ERROR_VALIDATION_FAILED_EXT)
    VGE_CASE(VK_ERROR_INVALID_SHADER_NV)
    VGE_CASE(VK_ERROR_INVALID_DRM_FORMAT_MODIFIER_PLANE_LAYOUT_EXT)
    VGE_CASE(VK_ERROR_NOT_PERMITTED_KHR)
    VGE_CASE(VK_ERROR_FULL_SCREEN_EXCLUSIVE_MODE_LOST_EXT)
    VGE_CASE(VK_THREAD_IDLE_KHR)
    VGE_CASE(VK_THREAD_DONE_KHR)
    VGE_CASE(VK_OPERATION_DEFERRED_KHR)
    VGE_CASE(VK_OPERATION_NOT_DEFERRED_KHR)
#undef VGE_CASE
    default:
      return "VkResult(" + std::to_string(int(r)) + ")";
  }
}

namespace {
std::string vk_error_message(const char* call, VkResult r, std::source_location where) {
  // Keep the path short: from "src/" on, so messages are the same on every machine.
  const char* file = where.file_name();
  if (const char* s = std::strstr(file, "src/")) file = s;
  // VGE_VK_CHECK passes the whole expression; the function name is enough.
  std::string fn(call);
  if (auto paren = fn.find('('); paren != std::string::npos) fn.resize(paren);
  return fn + " failed: " + vk_result_name(r) + " (" + file + ":" + std::to_string(where.line()) + ")";
}
}  // namespace

void log_vk_error(const char* call, VkResult r, std::source_location where) {
  try {
    std::fprintf(stderr, "vggt-edge: warning: %s\n", vk_error_message(call, r, where).c_str());
  } catch (...) {  // out of memory while formatting: the short form
    std::fprintf(stderr, "vggt-edge: warning: %s failed: VkResult %d\n", call, int(r));
  }
}

void throw_vk_error(const char* call, VkResult r, std::source_location where) {
  const std::string msg = vk_error_message(call, r, where);
  if (r == VK_ERROR_OUT_OF_DEVICE_MEMORY || r == VK_ERROR_OUT_OF_HOST_MEMORY)
    throw OutOfDeviceMemory(msg);
  throw VulkanError(msg, r);
}

}  // namespace vge
