#pragma once
// TUM RGB-D / ETH3D-SLAM list files (rgb.txt, depth.txt): one "timestamp path"
// per line, '#' comments, paths relative to the list's folder. Shared by the
// dataset readers (evaluation) and the frame sources (selection).
#include <filesystem>
#include <string>
#include <vector>

namespace vge::io {

struct TimedPath {
  double timestamp = 0;
  std::filesystem::path path;  // resolved against the list file's folder
};

// Throws vge::io::IoError naming the file (and line) when it cannot be read or
// a line is malformed. An empty list is returned as empty (callers decide).
std::vector<TimedPath> read_tum_list(const std::filesystem::path& list_file);

}  // namespace vge::io
