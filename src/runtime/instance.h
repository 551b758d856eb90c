#pragma once
// The Vulkan instance: loader, optional Khronos validation layer and a debug
// messenger that counts and prints every validation message.
#include <vulkan/vulkan.h>

#include <atomic>
#include <string>
#include <vector>

namespace vge {

struct InstanceOptions {
  bool validation = false;  // VGGT_EDGE_VALIDATE=1 turns it on (see validation_requested()).
  // The layer's synchronization validation too (VkValidationFeaturesEXT): read/write hazards
  // between dispatches, copies, host access and submissions. Slower; only with `validation`.
  bool sync_validation = false;
};

// True when VGGT_EDGE_VALIDATE is set to a non-empty value other than "0".
bool validation_requested();
// True when VGGT_EDGE_VALIDATE_SYNC is set likewise (it takes effect with VGGT_EDGE_VALIDATE).
bool sync_validation_requested();

class Instance {
 public:
  explicit Instance(const InstanceOptions& options);
  ~Instance();
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;

  VkInstance handle() const { return instance_; }
  bool validation_enabled() const { return messenger_ != VK_NULL_HANDLE; }
  uint32_t api_version() const { return api_version_; }

  // Validation errors and warnings seen so far (info/verbose are not counted).
  int validation_messages() const { return messages_.load(); }
  // All instances of the process, including messages emitted while destroying a
  // device (leaks): what test binaries check last.
  static int process_validation_messages();
  const std::vector<std::string>& last_messages() const { return last_; }

  std::vector<VkPhysicalDevice> physical_devices() const;

 private:
  static VKAPI_ATTR VkBool32 VKAPI_CALL on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                   VkDebugUtilsMessageTypeFlagsEXT types,
                                                   const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                   void* user);

  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  uint32_t api_version_ = VK_API_VERSION_1_1;
  std::atomic<int> messages_{0};
  std::vector<std::string> last_;
};

}  // namespace vge
