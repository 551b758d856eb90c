// Preloaded by tools/sanitize.sh: keeps the Vulkan driver and the validation layer loaded until
// the process ends. The loader dlclose()s them in vkDestroyInstance; LeakSanitizer then runs at
// exit with their globals (the roots of their live allocations) unmapped, reports everything
// they allocated as leaked and cannot name the library (so lsan.supp could not match it).
// RTLD_LOCAL: their symbols must not interpose the loader's (the layer exports vkGetInstanceProcAddr).
#include <dlfcn.h>

__attribute__((constructor)) static void keep_vulkan_libraries_loaded(void) {
  static const char* const libs[] = {"libvulkan_lvp.so", "libVkLayer_khronos_validation.so", "libvulkan.so.1"};
  for (unsigned i = 0; i < sizeof libs / sizeof libs[0]; ++i)
    dlopen(libs[i], RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);  // absent: nothing to keep
}
