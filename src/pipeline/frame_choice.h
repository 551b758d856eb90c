#pragma once
// Step 1 of reconstruct: which frames of INPUT go to the model. Reads every frame
// of the source (folder, TUM/ETH3D list, video, path list), embeds it (DINOv2 from the
// checkpoint's own aggregator.patch_embed, or the weight-free embedder) and picks
// `frames` of them with a selection strategy; "all"
// keeps every frame. The result names, for each chosen frame, the image file the
// preprocessing reads: the file itself, or for a video the frame saved as PNG
// (lossless, so the model sees the decoded pixels).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "io/frames.h"
#include "select/embedder.h"
#include "select/select.h"

namespace vge {
class Context;
}

namespace vge::pipeline {

struct FrameChoiceOptions {
  std::filesystem::path input;
  std::string strategy = "kcenter";  // uniform | random | kmeans | kcenter | online-kcenter | all
  int64_t frames = 8;                // K (ignored by "all"); more than the frames read: all of them
  bool frames_given = true;          // the user asked for K (a larger K than the input warns)
  select::Metric metric = select::Metric::Path;  // kcenter, online-kcenter
  uint64_t seed = 0;                 // random, kmeans
  int64_t stride = 1;                // keep every stride-th frame of the source
  double fps = 0;                    // videos: at most fps frames per second of video time (0: stride)
  bool strict = false;               // an unreadable frame is an error instead of skipped
  select::EmbedderOptions embedder;  // weights empty: the weight-free embedder
};

// "all" or one of select::parse_strategy's names; throws vge::Error listing the choices.
void check_strategy(const std::string& strategy);

struct ChosenFrame {
  int64_t index = 0;                // among the frames read (0..n-1)
  std::string name;                 // the source's name: image path, or "<video>#<frame number>"
  std::filesystem::path image;      // file to preprocess
  std::string export_name;          // file name in the outputs (COLMAP NAME, depth files): unique
  std::optional<double> timestamp;  // from a TUM/ETH3D list
};

struct FrameChoice {
  std::string source_kind;  // io::FrameSource::kind()
  int64_t n = 0;            // frames read
  int64_t skipped = 0;      // unreadable frames skipped
  std::map<std::pair<int, int>, int64_t> resolutions;  // (w, h) -> frames
  std::vector<ChosenFrame> frames;                     // ascending index
  nlohmann::json selection;                            // selection.json (no timings: deterministic)
  double embed_seconds = 0, select_seconds = 0;
};

// video_frames_dir: where a video's chosen frames are saved (created when needed).
// progress(frames read so far); warn gets each warning (skipped frames, clamped K, ...).
FrameChoice choose_frames(const FrameChoiceOptions& options, Context* gpu, const std::filesystem::path& video_frames_dir,
                          const std::function<void(int64_t)>& progress, const io::WarningSink& warn);

}  // namespace vge::pipeline
