#include "runtime/vk_check.h"

#include <cstring>

namespace vge {

const char* vk_result_name(VkResult r) {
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
#undef VGE_CASE
    default:
      return "VK_RESULT_UNKNOWN";
  }
}

void throw_vk_error(const char* call, VkResult r, std::source_location where) {
  // Keep the path short: from "src/" on, so messages are the same on every machine.
  const char* file = where.file_name();
  if (const char* s = std::strstr(file, "src/")) file = s;
  // VGE_VK_CHECK passes the whole expression; the function name is enough.
  std::string fn(call);
  if (auto paren = fn.find('('); paren != std::string::npos) fn.resize(paren);
  std::string msg = fn + " failed: " + vk_result_name(r) + " (" + file + ":" +
                    std::to_string(where.line()) + ")";
  if (r == VK_ERROR_OUT_OF_DEVICE_MEMORY || r == VK_ERROR_OUT_OF_HOST_MEMORY)
    throw OutOfDeviceMemory(msg);
  throw VulkanError(msg, r);
}

}  // namespace vge
