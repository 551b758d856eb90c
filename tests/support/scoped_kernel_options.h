#pragma once
// Kernel choices set on the test binary's context for one scope (the GEMM tests run every case
// on each kernel): restores the context's options afterwards, so a choice does not leak into the
// tests after it when a binary runs many tests in one process.
#include <functional>

#include "runtime/context.h"

namespace vge::test {

class ScopedKernelOptions {
 public:
  // Applies `edit` to a copy of the context's options and sets the result.
  ScopedKernelOptions(Context& ctx, const std::function<void(KernelOptions&)>& edit)
      : ctx_(ctx), saved_(ctx.kernel_options()) {
    KernelOptions o = saved_;
    edit(o);
    ctx_.set_kernel_options(o);
  }
  ~ScopedKernelOptions() { ctx_.set_kernel_options(saved_); }
  ScopedKernelOptions(const ScopedKernelOptions&) = delete;
  ScopedKernelOptions& operator=(const ScopedKernelOptions&) = delete;

 private:
  Context& ctx_;
  KernelOptions saved_;
};

}  // namespace vge::test
