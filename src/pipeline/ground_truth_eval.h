#pragma once
// Step 5 of reconstruct, when INPUT is a posed sequence (a TUM/ETH3D folder, or its
// rgb.txt, next to a groundtruth.txt): the chosen frames' estimated poses against
// their ground truth. Writes
//   eval.json            ATE of the camera centres after Sim(3) alignment (VGGT's poses
//                        have no metric scale), and VGGT's pose AUC (gauge-free)
//   trajectory_plot.png  XY plot, ground truth vs the aligned estimate
//   groundtruth.tum      the ground truth at the chosen frames' timestamps, so
//                        `evo_ape tum groundtruth.tum trajectory.tum -as` reproduces the ATE
// Fewer than 3 frames with ground truth: eval.json says why there is no ATE.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "io/frames.h"
#include "pipeline/frame_geometry.h"

namespace vge::pipeline {

// The dataset folder when `input` has ground truth (input/rgb.txt or input = rgb.txt,
// and groundtruth.txt beside it); nullopt otherwise.
std::optional<std::filesystem::path> ground_truth_root(const std::filesystem::path& input);

// Writes the files above into `folder` and returns eval.json's content; `files`
// receives the names written.
nlohmann::json evaluate_against_ground_truth(const std::filesystem::path& dataset_root,
                                             const std::vector<ChosenFrame>& chosen,
                                             const std::vector<FrameGeometry>& frames,
                                             const std::filesystem::path& folder, std::vector<std::string>& files,
                                             const io::WarningSink& warn);

}  // namespace vge::pipeline
