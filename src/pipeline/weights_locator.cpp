#include "pipeline/weights_locator.h"

#include <cstdlib>

#include "vggt_edge/error.h"

namespace vge::pipeline {

namespace fs = std::filesystem;

namespace {

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : std::string();
}

void require_file(const fs::path& p, const std::string& what) {
  std::error_code ec;
  if (fs::is_regular_file(p, ec)) return;
  if (fs::exists(p, ec)) throw Error(what + " " + p.string() + ": not a regular file (expected a .safetensors checkpoint)");
  throw Error(what + " " + p.string() + ": no such file");
}

}  // namespace

fs::path cache_dir() {
  // XDG base directory spec: a relative XDG_CACHE_HOME is invalid and ignored.
  const std::string xdg = env("XDG_CACHE_HOME");
  if (!xdg.empty() && fs::path(xdg).is_absolute()) return fs::path(xdg) / "vggt-edge";
  const std::string home = env("HOME");
  if (!home.empty()) return fs::path(home) / ".cache" / "vggt-edge";
  return {};
}

fs::path default_weights_path() {
  const fs::path dir = cache_dir();
  return dir.empty() ? fs::path() : dir / "model.safetensors";
}

std::optional<WeightsLocation> find_weights(const std::string& flag) {
  if (!flag.empty()) {
    require_file(flag, "--weights");
    return WeightsLocation{flag, "--weights"};
  }
  const std::string from_env = env("VGGT_EDGE_WEIGHTS");
  if (!from_env.empty()) {
    require_file(from_env, "VGGT_EDGE_WEIGHTS=");
    return WeightsLocation{from_env, "VGGT_EDGE_WEIGHTS"};
  }
  const fs::path cache = default_weights_path();
  std::error_code ec;
  if (!cache.empty() && fs::is_regular_file(cache, ec)) return WeightsLocation{cache, "cache"};
  return std::nullopt;
}

WeightsLocation require_weights(const std::string& flag) {
  if (auto w = find_weights(flag)) return *w;
  throw Error(missing_weights_message());
}

std::string missing_weights_message() {
  const fs::path cache = default_weights_path();
  const std::string where = cache.empty() ? std::string("(no cache path: HOME is not set)") : cache.string();
  return "no VGGT weights: --weights not given, VGGT_EDGE_WEIGHTS not set, and no file at " + where +
         ".\n"
         "Get the official checkpoint (about 5 GB):\n"
         "  the Hugging Face model facebook/VGGT-1B, file model.safetensors:\n"
         "    huggingface-cli download facebook/VGGT-1B model.safetensors --local-dir " +
         (cache.empty() ? std::string("DIR") : cache.parent_path().string()) +
         "\n"
         "  or: curl -L -o model.safetensors https://huggingface.co/facebook/VGGT-1B/resolve/main/model.safetensors\n"
         "  License: VGGT-1B is released under CC BY-NC 4.0 (non-commercial use); check the model card\n"
         "  (https://huggingface.co/facebook/VGGT-1B) before you use it.\n"
         "Then pass --weights model.safetensors, set VGGT_EDGE_WEIGHTS, or put it at " + where +
         ".\n"
         "Smaller and faster: quantize it once and use the result the same way:\n"
         "  vggt-edge quantize --weights model.safetensors --scheme int8 --out model-int8.safetensors\n"
         "  (int4 too; see `vggt-edge quantize --help`).";
}

}  // namespace vge::pipeline
