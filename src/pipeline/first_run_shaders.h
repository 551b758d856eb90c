#pragma once
// Which pipelines this machine has already compiled, so that a first run says it is compiling
// instead of looking hung. lavapipe (llvmpipe) compiles a pipeline with LLVM at its first
// dispatch (seconds for the big GEMM tiles) and keeps the result in Mesa's disk cache
// (MESA_SHADER_CACHE_DIR, ~/.cache/mesa_shader_cache); we cannot ask Mesa what it holds, so a
// small log of the kernel keys that completed a run on this device and this build's shaders
// stands in: $XDG_CACHE_HOME/vggt-edge/compiled-kernels/<hash of device, driver, SPIR-V>.txt.
// Clearing Mesa's cache without it makes the next run compile silently again (harmless).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "runtime/context.h"

namespace vge::pipeline {

class FirstRunShaders {
 public:
  // Loads the log for ctx's device (an unreadable or missing log is an empty one) and watches
  // the pipelines ctx builds until destroyed.
  explicit FirstRunShaders(Context& ctx);
  ~FirstRunShaders();
  FirstRunShaders(const FirstRunShaders&) = delete;
  FirstRunShaders& operator=(const FirstRunShaders&) = delete;

  // Pipelines built so far in this run that the log does not know: compiled on first use.
  int new_kernels() const { return int(new_.size()); }
  int known_kernels() const { return int(known_.size()); }
  const std::filesystem::path& log_path() const { return path_; }
  // For a progress line: " (first run on this machine: compiling N shaders as they are first
  // used)", or "" when nothing new was built.
  std::string progress_note() const;
  // For a report: {"new_on_this_machine", "known", "log"}.
  nlohmann::json report() const;
  // Adds this run's new kernels to the log (atomically; a cache: failures are ignored).
  void save() const;

 private:
  Context& ctx_;
  std::filesystem::path path_;
  std::set<std::string> known_, new_;
};

}  // namespace vge::pipeline
