// COLMAP's camera model table (colmap/sensor/models.h: the ids binary models store and
// each model's parameter count) and the export format names.
#include <array>
#include <string>

#include "io/colmap.h"
#include "vggt_edge/error.h"

namespace vge::io {

namespace {

struct CameraModelInfo {
  const char* name;
  int id;
  int params;
};

// Ids are COLMAP's: a binary cameras.bin is unreadable by COLMAP if they differ.
constexpr std::array<CameraModelInfo, 11> kCameraModels = {{{"SIMPLE_PINHOLE", 0, 3},
                                                            {"PINHOLE", 1, 4},
                                                            {"SIMPLE_RADIAL", 2, 4},
                                                            {"RADIAL", 3, 5},
                                                            {"OPENCV", 4, 8},
                                                            {"OPENCV_FISHEYE", 5, 8},
                                                            {"FULL_OPENCV", 6, 12},
                                                            {"FOV", 7, 5},
                                                            {"SIMPLE_RADIAL_FISHEYE", 8, 4},
                                                            {"RADIAL_FISHEYE", 9, 5},
                                                            {"THIN_PRISM_FISHEYE", 10, 12}}};

}  // namespace

int colmap_camera_model_id(const std::string& name) {
  for (const auto& m : kCameraModels)
    if (name == m.name) return m.id;
  return -1;
}

const char* colmap_camera_model_name(int id) {
  for (const auto& m : kCameraModels)
    if (id == m.id) return m.name;
  return nullptr;
}

int colmap_camera_model_params(const std::string& name) {
  for (const auto& m : kCameraModels)
    if (name == m.name) return m.params;
  return -1;
}

ColmapFormat parse_colmap_format(const std::string& s) {
  if (s == "text") return ColmapFormat::Text;
  if (s == "binary") return ColmapFormat::Binary;
  if (s == "both") return ColmapFormat::Both;
  throw UsageError("--colmap-format " + s + ": expected text, binary or both");
}

std::vector<std::string> colmap_file_names(ColmapFormat format) {
  std::vector<std::string> names;
  for (const char* part : {"cameras", "images", "points3D"}) {
    if (format != ColmapFormat::Binary) names.push_back(std::string(part) + ".txt");
    if (format != ColmapFormat::Text) names.push_back(std::string(part) + ".bin");
  }
  return names;
}

}  // namespace vge::io
