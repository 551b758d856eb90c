#pragma once
// llvmpipe (Mesa's CPU rasteriser under lavapipe) compiles every shader for one vector width,
// LP_NATIVE_VECTOR_WIDTH bits, read once when the driver loads. Mesa caps its default at 256
// bits (8 fp32 lanes, the subgroup size) even where the host has AVX-512. On an AVX-512 host
// (measured on Zen 4, Mesa 22.3.6, issue 15) 512 bits (16 lanes) runs our kernels 10-30 %
// faster, the same kernels and the same compile time, and VGGT-1B int8 at 518x392 about 12 %
// faster (README, *Performance*). So before the first Vulkan instance, where the user has not
// set the variable, we set it to 512 on hosts with AVX-512 (F, BW, DQ, VL). It is read only
// by llvmpipe: other drivers never see a difference. A user's own value, any value, is kept
// (LP_NATIVE_VECTOR_WIDTH=256 restores Mesa's default).
#include <string>

namespace vge {

struct LlvmpipeWidth {
  std::string value;        // LP_NATIVE_VECTOR_WIDTH as the driver will read it ("" = Mesa's default)
  bool set_by_us = false;   // we set it (unset before, AVX-512 host)
  std::string why;          // one line for `info`
};

// AVX-512 F, BW, DQ and VL (x86-64 with GCC/Clang; false elsewhere).
bool host_has_avx512();

// Idempotent; call before the first vkCreateInstance of the process (Instance does).
const LlvmpipeWidth& choose_llvmpipe_vector_width();

}  // namespace vge
