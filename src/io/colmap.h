#pragma once
// COLMAP sparse models, as COLMAP writes them and ETH3D's multi-view stereo data ships
// them: text (cameras.txt, images.txt, points3D.txt) and binary (cameras.bin, images.bin,
// points3D.bin; COLMAP's documented little-endian layout, colmap_binary.cpp). Poses are
// world-to-camera with the quaternion scalar first (io/pose_conventions.h).
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "io/ply.h"
#include "io/pose_conventions.h"
#include "io/trajectory.h"

namespace vge::io {

struct ColmapCamera {
  uint32_t id = 0;
  std::string model;  // PINHOLE, SIMPLE_RADIAL, THIN_PRISM_FISHEYE, ...
  int width = 0, height = 0;
  std::vector<double> params;  // as listed for the model (PINHOLE: fx fy cx cy)
};

struct ColmapPoint2D {
  double x = 0, y = 0;
  int64_t point3d_id = -1;  // -1: not triangulated
};

struct ColmapImage {
  uint32_t id = 0;
  WorldToCamera pose;
  uint32_t camera_id = 0;
  std::string name;
  std::vector<ColmapPoint2D> points2d;
};

struct ColmapPoint3D {
  uint64_t id = 0;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  std::array<uint8_t, 3> rgb{0, 0, 0};
  double error = 0;
  std::vector<std::pair<uint32_t, uint32_t>> track;  // (image id, index into its points2d)
};

struct ColmapModel {
  std::vector<ColmapCamera> cameras;
  std::vector<ColmapImage> images;
  std::vector<ColmapPoint3D> points;
};

enum class ColmapFormat { Text, Binary, Both };
ColmapFormat parse_colmap_format(const std::string& s);  // "text" | "binary" | "both"; UsageError otherwise
// The files a format writes, relative to the model folder (cameras, images, points3D).
std::vector<std::string> colmap_file_names(ColmapFormat format);

// COLMAP's camera models: name <-> the id binary files store, and the parameter count
// (colmap/sensor/models.h). -1 / nullptr for an unknown one.
int colmap_camera_model_id(const std::string& name);
const char* colmap_camera_model_name(int id);
int colmap_camera_model_params(const std::string& name);

// Reads <folder>/{cameras,images,points3D}.bin when cameras.bin and images.bin are there
// (COLMAP's own preference), else the .txt files; points3D is optional in both. Malformed
// lines, unknown camera ids and wrong parameter counts throw IoError "file:line" (text) or
// "file: byte N: ..." (binary).
ColmapModel read_colmap_model(const std::filesystem::path& folder);
ColmapModel read_colmap_model_text(const std::filesystem::path& folder);
ColmapModel read_colmap_model_binary(const std::filesystem::path& folder);
// Creates the folder if needed; each file written atomically.
void write_colmap_model(const std::filesystem::path& folder, const ColmapModel& model, bool overwrite = false,
                        ColmapFormat format = ColmapFormat::Text);

// One reconstructed frame for export: a PINHOLE camera of its own (VGGT predicts
// intrinsics per frame) and its camera-to-world pose.
struct ColmapExportFrame {
  std::string name;
  int width = 0, height = 0;
  PinholeIntrinsics intrinsics;
  CameraToWorld pose;
};
// Image and camera ids are 1-based in frame order; points3D from the cloud (no tracks).
// shared_camera: one camera per distinct image size (one for all frames when they share a
// size; COLMAP then refines a single set of intrinsics), its parameters the mean of the
// frames' own; otherwise one camera per frame (VGGT predicts intrinsics per frame).
ColmapModel make_colmap_model(const std::vector<ColmapExportFrame>& frames, const PointCloud& cloud = {},
                              bool shared_camera = false);

// The model's images as a camera-to-world trajectory, sorted by image name; the
// stamp is the index in that order. `names` (optional) receives the names.
Trajectory colmap_trajectory(const ColmapModel& model, std::vector<std::string>* names = nullptr);

}  // namespace vge::io
