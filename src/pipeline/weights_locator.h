#pragma once
// Where the VGGT checkpoint comes from, in order: --weights, else $VGGT_EDGE_WEIGHTS,
// else the cache file ($XDG_CACHE_HOME/vggt-edge/model.safetensors, or
// ~/.cache/vggt-edge/model.safetensors). A path the user named that does not exist is
// an error naming it (never a silent fall-through to the next place); when no place
// has a checkpoint, the error says how to get the official one.
#include <filesystem>
#include <optional>
#include <string>

namespace vge::pipeline {

struct WeightsLocation {
  std::filesystem::path path;
  std::string source;  // "--weights", "VGGT_EDGE_WEIGHTS" or "cache"
};

// vggt-edge's cache folder: $XDG_CACHE_HOME/vggt-edge (when absolute), else $HOME/.cache/vggt-edge,
// else empty.
std::filesystem::path cache_dir();

// cache_dir()/model.safetensors, else empty.
std::filesystem::path default_weights_path();

// nullopt when nothing is configured and the cache file is absent. Throws vge::Error
// when `flag` or $VGGT_EDGE_WEIGHTS names a file that does not exist.
std::optional<WeightsLocation> find_weights(const std::string& flag);

// find_weights, or vge::Error with missing_weights_message().
WeightsLocation require_weights(const std::string& flag);

// How to get the official checkpoint (Hugging Face facebook/VGGT-1B, model.safetensors,
// its license), where to put it, and how to quantize it.
std::string missing_weights_message();

}  // namespace vge::pipeline
