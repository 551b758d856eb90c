#pragma once
// `vggt-edge reconstruct` as a library call: frames in, exported 3D out.
//   1. checks     the output folder can be made, the checkpoint fits the config
//   2. select     read + embed every frame, choose K (frame_choice.h)
//   3. preprocess the chosen images as the official load_and_preprocess_images
//   4. inference  VGGT on the Vulkan device
//   5. export     points.ply, colmap/, trajectory.tum (scene_exports.h)
//   6. eval       when INPUT has ground truth (ground_truth_eval.h)
//   7. depth      depth/: maps and previews, metric when 6 gave a Sim(3) scale (depth_exports.h)
//   8. view       with options.view: view.html from the folder's own files (view/view_page.h)
// then selection.json and report.json, and the folder is renamed into place
// (staged_output_dir.h): a failure at any step leaves no output folder behind.
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "io/preprocess.h"
#include "model/config.h"
#include "pipeline/frame_choice.h"
#include "pipeline/scene_exports.h"
#include "view/view_page.h"

namespace vge {
class Context;
}

namespace vge::pipeline {

struct ReconstructOptions {
  std::filesystem::path input, out;
  std::filesystem::path weights;      // an existing checkpoint (weights_locator.h finds it)
  std::string weights_source;         // how it was found, for the report
  std::filesystem::path config;       // empty: VGGT-1B
  FrameChoiceOptions frames;          // input is copied from `input`
  io::PreprocessMode mode = io::PreprocessMode::Crop;
  int target_size = 518;              // model input width (crop) / longest side (pad); multiple of 14
  model::HeadSet heads = {true, true, true, false};
  CloudOptions cloud;
  ColmapOptions colmap;               // --colmap-format, --colmap-shared-camera
  std::string residency = "auto";     // weights: auto | stream | resident
  int64_t track_points = 256;         // track head: queries on a grid over frame 0's image
  std::optional<view::ViewOptions> view;  // also write view.html (its overwrite is not used)
  bool overwrite = false;
};

// What a front end shows. Every member may be empty.
struct ReconstructCallbacks {
  std::function<void(const std::string& stage)> stage_begin;
  std::function<void(const std::string& stage, double seconds, const std::string& summary)> stage_end;
  std::function<void(const std::string& stage, const std::string& progress)> progress;  // "aggregator 3/24"
  std::function<void(const std::string& warning)> warn;
};

struct ReconstructResult {
  std::filesystem::path out;  // the finished folder
  nlohmann::json report;      // report.json's content
};

// ctx: the device to run on (null: a new Context with the default device choice).
// Throws vge::Error (io::IoError, model::CheckpointError, ...) with a message for the user.
ReconstructResult reconstruct(const ReconstructOptions& options, const ReconstructCallbacks& callbacks = {},
                              Context* ctx = nullptr);

// Options a front end got from the user that cannot work, as one vge::UsageError (before any work).
void validate_options(const ReconstructOptions& options);

}  // namespace vge::pipeline
