#pragma once
// Compute pipelines from embedded SPIR-V. A kernel is identified by its shader
// variant and its specialization constants (tile and workgroup sizes chosen
// from the device's limits); pipelines are built once per context and share a
// VkPipelineCache.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <string>
#include <vector>

namespace vge {

enum class BindingKind : uint8_t {
  Storage,       // layout(std430) buffer
  UniformTexel,  // uniform textureBuffer / utextureBuffer (read-only, fast on llvmpipe)
};

struct KernelSpec {
  std::string shader;                 // embedded shader name, e.g. "gemm_f32"
  std::vector<BindingKind> bindings;  // binding i of set 0
  uint32_t push_size = 0;             // bytes of the shader's push-constant block
  std::vector<uint32_t> spec;         // value of constant_id i (floats bit-cast by the caller)
  uint32_t required_subgroup_size = 0;  // 0: driver's choice (applied where the device can pin it)
  bool require_full_subgroups = false;  // every subgroup fully active; refused where the device cannot

  std::string key() const;
};

struct Kernel {
  KernelSpec spec;
  VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkPipeline pipeline = VK_NULL_HANDLE;
};

}  // namespace vge
