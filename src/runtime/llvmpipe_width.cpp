#include "runtime/llvmpipe_width.h"

#include <cstdlib>
#include <mutex>

namespace vge {

bool host_has_avx512() {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
         __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl");
#else
  return false;
#endif
}

namespace {

LlvmpipeWidth decide() {
  constexpr const char* kVar = "LP_NATIVE_VECTOR_WIDTH";
  LlvmpipeWidth w;
  if (const char* v = std::getenv(kVar)) {
    w.value = v;
    w.why = std::string(kVar) + "=" + v + " (yours)";
    return w;
  }
  if (!host_has_avx512()) {
    w.why = std::string(kVar) + " unset: Mesa's default (256 bits; this host has no AVX-512)";
    return w;
  }
  // Not overwriting (0): another thread of the program may have set it meanwhile.
  ::setenv(kVar, "512", 0);
  const char* now = std::getenv(kVar);
  w.value = now ? now : "";
  w.set_by_us = w.value == "512";
  w.why = w.set_by_us ? std::string(kVar) + "=512 (set by vggt-edge: AVX-512 host, 16-lane llvmpipe runs our "
                                            "kernels faster; set " + kVar + "=256 for Mesa's default)"
                      : std::string(kVar) + "=" + w.value + " (yours)";
  return w;
}

}  // namespace

const LlvmpipeWidth& choose_llvmpipe_vector_width() {
  static std::once_flag once;
  static LlvmpipeWidth chosen;
  std::call_once(once, [] { chosen = decide(); });
  return chosen;
}

}  // namespace vge
