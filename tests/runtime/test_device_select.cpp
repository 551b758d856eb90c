// Device choice: discrete > integrated > virtual > CPU, overrides by index or
// name, and clear errors when nothing usable is there.
#include <gtest/gtest.h>

#include "runtime/device_select.h"
#include "runtime/vk_check.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

DeviceCaps fake(const char* name, VkPhysicalDeviceType t, bool compute = true) {
  DeviceCaps c;
  c.name = name;
  c.vk_type = t;
  c.compute_queue_family = compute ? 0 : UINT32_MAX;
  return c;
}

TEST(DeviceSelect, PrefersDiscreteThenIntegratedThenCpu) {
  std::vector<DeviceCaps> d{fake("llvmpipe", VK_PHYSICAL_DEVICE_TYPE_CPU),
                            fake("Intel UHD", VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU),
                            fake("RTX 4090", VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU)};
  EXPECT_EQ(choose_device(d, ""), 2u);
  d.pop_back();
  EXPECT_EQ(choose_device(d, ""), 1u);
  d.pop_back();
  EXPECT_EQ(choose_device(d, ""), 0u) << "a CPU device such as lavapipe is a valid device";
}

TEST(DeviceSelect, SkipsDevicesWithoutCompute) {
  std::vector<DeviceCaps> d{fake("display only", VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU, false),
                            fake("llvmpipe", VK_PHYSICAL_DEVICE_TYPE_CPU)};
  EXPECT_EQ(choose_device(d, ""), 1u);
}

TEST(DeviceSelect, OverrideByIndexOrNameSubstring) {
  std::vector<DeviceCaps> d{fake("llvmpipe (LLVM 15)", VK_PHYSICAL_DEVICE_TYPE_CPU),
                            fake("AMD Radeon", VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU)};
  EXPECT_EQ(choose_device(d, "0"), 0u);
  EXPECT_EQ(choose_device(d, "LLVMPIPE"), 0u);
  EXPECT_EQ(choose_device(d, "radeon"), 1u);
}

TEST(DeviceSelect, ErrorsNameTheProblem) {
  std::vector<DeviceCaps> none;
  try {
    choose_device(none, "");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("mesa-vulkan-drivers"), std::string::npos) << e.what();
  }
  std::vector<DeviceCaps> d{fake("llvmpipe", VK_PHYSICAL_DEVICE_TYPE_CPU)};
  try {
    choose_device(d, "nvidia");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("0: llvmpipe"), std::string::npos) << e.what();
  }
  EXPECT_THROW(choose_device(d, "7"), Error);
}

TEST(DeviceCapsQuery, RealDeviceReportsSaneLimits) {
  const DeviceCaps& c = context().caps();
  EXPECT_FALSE(c.name.empty());
  EXPECT_GE(c.max_storage_buffer_range, 1u << 27) << "Vulkan guarantees at least 128 MiB... on lavapipe";
  EXPECT_GE(c.max_push_constants_size, 128u);
  EXPECT_GE(c.subgroup_size, 1u);
  EXPECT_TRUE(c.subgroup_arithmetic) << "the kernels need subgroup arithmetic";
  EXPECT_FALSE(c.heaps.empty());
  EXPECT_NE(c.compute_queue_family, UINT32_MAX);
  EXPECT_TRUE(context().instance().validation_enabled() || !validation_requested());
}

// VkResult names in error messages: the debug-layer and permission codes by name, and an
// unknown code still says which one it was.
TEST(VkCheck, ResultNamesIncludeLayerCodesAndUnknownNumbers) {
  EXPECT_EQ(vk_result_name(VK_ERROR_VALIDATION_FAILED_EXT), "VK_ERROR_VALIDATION_FAILED_EXT");
  EXPECT_EQ(vk_result_name(VK_ERROR_NOT_PERMITTED_KHR), "VK_ERROR_NOT_PERMITTED_KHR");
  EXPECT_EQ(vk_result_name(VkResult(-1234567)), "VkResult(-1234567)");
  try {
    vk_check(VK_ERROR_DEVICE_LOST, "vkQueueSubmit(queue, 1, &si, fence)");
    FAIL() << "vk_check did not throw";
  } catch (const VulkanError& e) {
    EXPECT_EQ(e.result(), VK_ERROR_DEVICE_LOST);
    const std::string msg = e.what();
    EXPECT_NE(msg.find("vkQueueSubmit failed: VK_ERROR_DEVICE_LOST ("), std::string::npos) << msg;
    EXPECT_NE(msg.find("test_device_select.cpp:"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace vge::test
