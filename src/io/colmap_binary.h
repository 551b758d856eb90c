#pragma once
// COLMAP's binary files one by one (colmap_binary.cpp); colmap_read.cpp and colmap_write.cpp
// handle the model folder for text and binary alike.
#include <filesystem>
#include <string>
#include <vector>

#include "io/colmap.h"

namespace vge::io::colmap_binary {

std::string cameras_bytes(const ColmapModel& m);
std::string images_bytes(const ColmapModel& m);
std::string points_bytes(const ColmapModel& m);

std::vector<ColmapCamera> read_cameras(const std::filesystem::path& file);
std::vector<ColmapImage> read_images(const std::filesystem::path& file, const std::vector<ColmapCamera>& cameras);
std::vector<ColmapPoint3D> read_points(const std::filesystem::path& file);

}  // namespace vge::io::colmap_binary
