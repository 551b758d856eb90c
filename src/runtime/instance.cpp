#include "runtime/instance.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "runtime/llvmpipe_width.h"
#include "runtime/vk_check.h"

namespace vge {

namespace {
constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

bool has_layer(const char* name) {
  uint32_t n = 0;
  VGE_VK_CHECK(vkEnumerateInstanceLayerProperties(&n, nullptr));
  std::vector<VkLayerProperties> layers(n);
  VGE_VK_CHECK(vkEnumerateInstanceLayerProperties(&n, layers.data()));
  layers.resize(n);
  for (auto& l : layers)
    if (std::strcmp(l.layerName, name) == 0) return true;
  return false;
}

// `layer`: the extensions that layer provides; null: the loader's and drivers'.
bool has_instance_extension(const char* name, const char* layer = nullptr) {
  uint32_t n = 0;
  VGE_VK_CHECK(vkEnumerateInstanceExtensionProperties(layer, &n, nullptr));
  std::vector<VkExtensionProperties> exts(n);
  VGE_VK_CHECK(vkEnumerateInstanceExtensionProperties(layer, &n, exts.data()));
  exts.resize(n);
  for (auto& e : exts)
    if (std::strcmp(e.extensionName, name) == 0) return true;
  return false;
}
}  // namespace

namespace {
std::atomic<int> g_process_messages{0};
}  // namespace

int Instance::process_validation_messages() { return g_process_messages.load(); }

namespace {
bool env_flag(const char* name) {
  const char* v = std::getenv(name);
  return v && *v && std::strcmp(v, "0") != 0;
}
}  // namespace

bool validation_requested() { return env_flag("VGGT_EDGE_VALIDATE"); }
bool sync_validation_requested() { return env_flag("VGGT_EDGE_VALIDATE_SYNC"); }

Instance::Instance(const InstanceOptions& options) {
  choose_llvmpipe_vector_width();  // before the loader loads a driver (llvmpipe reads it once)
  uint32_t loader_version = VK_API_VERSION_1_0;
  if (vkEnumerateInstanceVersion(&loader_version) != VK_SUCCESS) loader_version = VK_API_VERSION_1_0;
  if (loader_version < VK_API_VERSION_1_1)
    throw Error("the Vulkan loader supports only Vulkan 1.0; vggt-edge needs 1.1 or newer");
  // Ask for the newest version we know; the device's own version bounds what we use.
  api_version_ = loader_version >= VK_API_VERSION_1_3 ? VK_API_VERSION_1_3 : loader_version;

  std::vector<const char*> layers;
  std::vector<const char*> extensions;
  bool validate = options.validation;
  if (validate) {
    if (!has_layer(kValidationLayer))
      throw Error(
          "VGGT_EDGE_VALIDATE is set but the Khronos validation layer is not installed "
          "(Debian: apt-get install vulkan-validationlayers)");
    layers.push_back(kValidationLayer);
    if (!has_instance_extension(VK_EXT_DEBUG_UTILS_EXTENSION_NAME))
      throw Error("validation requested but VK_EXT_debug_utils is missing");
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    if (options.sync_validation) {
      if (!has_instance_extension(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME, kValidationLayer))
        throw Error("VGGT_EDGE_VALIDATE_SYNC is set but the validation layer lacks VK_EXT_validation_features");
      extensions.push_back(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
    }
  }
  // Portability drivers (MoltenVK) are only listed when the application opts in.
  VkInstanceCreateFlags flags = 0;
  if (has_instance_extension("VK_KHR_portability_enumeration")) {
    extensions.push_back("VK_KHR_portability_enumeration");
    flags |= 0x00000001;  // VK_INSTANCE_CREATE_ENUMERATE_PORTABILITY_BIT_KHR
  }

  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "vggt-edge";
  app.pEngineName = "vggt-edge";
  app.apiVersion = api_version_;

  VkDebugUtilsMessengerCreateInfoEXT dbg{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  dbg.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                        VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  dbg.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                    VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  dbg.pfnUserCallback = &Instance::on_message;
  dbg.pUserData = this;

  VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  info.flags = flags;
  info.pApplicationInfo = &app;
  info.enabledLayerCount = static_cast<uint32_t>(layers.size());
  info.ppEnabledLayerNames = layers.data();
  info.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();
  if (validate) info.pNext = &dbg;  // also catches messages from vkCreateInstance itself
  // The layer reads VkValidationFeaturesEXT from the create info (1.3.239 also honours
  // VK_LAYER_ENABLES=VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT; this way needs
  // no layer settings file or variable of its own).
  const VkValidationFeatureEnableEXT sync = VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT;
  VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
  features.enabledValidationFeatureCount = 1;
  features.pEnabledValidationFeatures = &sync;
  if (validate && options.sync_validation) {
    features.pNext = info.pNext;  // not in dbg's chain: dbg also creates the messenger below
    info.pNext = &features;
  }

  VkResult r = vkCreateInstance(&info, nullptr, &instance_);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER)
    throw Error(
        "no Vulkan driver found (vkCreateInstance: VK_ERROR_INCOMPATIBLE_DRIVER). Install one: on "
        "Debian/Ubuntu `apt-get install mesa-vulkan-drivers` gives the lavapipe CPU driver");
  vk_check(r, "vkCreateInstance");

  if (validate) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
    if (!create) throw Error("vkCreateDebugUtilsMessengerEXT is not available");
    VGE_VK_CHECK(create(instance_, &dbg, nullptr, &messenger_));
  }
}

Instance::~Instance() {
  if (messenger_) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(instance_, messenger_, nullptr);
  }
  if (instance_) vkDestroyInstance(instance_, nullptr);
}

std::vector<VkPhysicalDevice> Instance::physical_devices() const {
  uint32_t n = 0;
  VGE_VK_CHECK(vkEnumeratePhysicalDevices(instance_, &n, nullptr));
  std::vector<VkPhysicalDevice> devices(n);
  VGE_VK_CHECK(vkEnumeratePhysicalDevices(instance_, &n, devices.data()));
  devices.resize(n);
  return devices;
}

VkBool32 Instance::on_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                              VkDebugUtilsMessageTypeFlagsEXT /*types*/,
                              const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  auto* self = static_cast<Instance*>(user);
  const char* level =
      (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "error" : "warning";
  std::fprintf(stderr, "[vulkan validation %s] %s\n", level, data->pMessage);
  self->messages_.fetch_add(1);
  g_process_messages.fetch_add(1);
  if (self->last_.size() < 16) self->last_.emplace_back(data->pMessage);
  return VK_FALSE;
}

}  // namespace vge
