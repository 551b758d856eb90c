#include "pipeline/first_run_shaders.h"

#include <fstream>
#include <sstream>

#include "io/atomic_file.h"
#include "pipeline/weights_locator.h"
#include "runtime/shader_registry.h"

namespace vge::pipeline {

namespace fs = std::filesystem;

namespace {

uint64_t fnv1a(uint64_t h, const void* data, size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

// Same device, same driver build, same shaders: the compiled variants can be reused.
std::string log_name(const DeviceCaps& caps) {
  uint64_t h = 1469598103934665603ull;
  h = fnv1a(h, caps.name.data(), caps.name.size());
  h = fnv1a(h, caps.driver_info.data(), caps.driver_info.size());
  for (const auto& s : shaders::all()) h = fnv1a(h, s.words.data(), s.words.size_bytes());
  std::ostringstream o;
  o << std::hex << h << ".txt";
  return o.str();
}

}  // namespace

FirstRunShaders::FirstRunShaders(Context& ctx) : ctx_(ctx) {
  const fs::path root = cache_dir();
  if (!root.empty()) path_ = root / "compiled-kernels" / log_name(ctx.caps());
  if (!path_.empty()) {
    std::ifstream in(path_);
    for (std::string line; std::getline(in, line);)
      if (!line.empty()) known_.insert(line);
  }
  ctx_.set_kernel_observer([this](const KernelSpec& spec) {
    std::string key = spec.key();
    if (!known_.count(key)) new_.insert(std::move(key));
  });
}

FirstRunShaders::~FirstRunShaders() { ctx_.set_kernel_observer({}); }

std::string FirstRunShaders::progress_note() const {
  const int n = new_kernels();
  return n ? " (first run on this machine: compiling " + std::to_string(n) + " shaders as they are first used)"
           : std::string();
}

nlohmann::json FirstRunShaders::report() const {
  return {{"new_on_this_machine", new_kernels()}, {"known", known_kernels()}, {"log", log_path().string()}};
}

void FirstRunShaders::save() const {
  if (path_.empty() || new_.empty()) return;
  try {
    std::error_code ec;
    fs::create_directories(path_.parent_path(), ec);
    std::string text;
    for (const auto& k : known_) text += k + "\n";
    for (const auto& k : new_) text += k + "\n";
    io::write_file_atomic(path_, text, true);
  } catch (const std::exception&) {
    // A cache: the next run only loses the message.
  }
}

}  // namespace vge::pipeline
