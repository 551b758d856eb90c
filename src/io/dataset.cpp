#include "io/dataset.h"

#include <algorithm>
#include <cctype>
#include <string>

#include "io/atomic_file.h"
#include "io/dataset_text_lines.h"
#include "io/tum_list.h"

namespace vge::io {

namespace fs = std::filesystem;

size_t Dataset::frames_with_gt() const {
  return static_cast<size_t>(std::count_if(frames.begin(), frames.end(), [](const auto& f) { return f.gt.has_value(); }));
}

Trajectory Dataset::gt_at_frames() const {
  Trajectory t;
  for (const auto& f : frames)
    if (f.gt) t.push_back(f.timestamp, *f.gt);
  return t;
}

PinholeIntrinsics read_calibration(const fs::path& file) {
  TextLines lines(file);
  if (!lines.next()) throw IoError(file.string() + ": empty (expected 'fx fy cx cy')");
  const auto f = lines.fields();
  if (f.size() != 4) lines.fail("expected 4 numbers 'fx fy cx cy', got '" + lines.line() + "'");
  PinholeIntrinsics k{lines.to_double(f[0], "fx"), lines.to_double(f[1], "fy"), lines.to_double(f[2], "cx"),
                      lines.to_double(f[3], "cy")};
  if (k.fx <= 0 || k.fy <= 0) lines.fail("focal lengths must be positive in '" + lines.line() + "'");
  return k;
}

Dataset read_slam_dataset(const fs::path& folder, const AssociationOptions& options) {
  Dataset ds;
  ds.root = folder;
  const auto rgb = read_tum_list(folder / "rgb.txt");
  if (rgb.empty()) throw IoError((folder / "rgb.txt").string() + ": lists no images");
  std::vector<double> rgb_stamps;
  for (const auto& e : rgb) {
    ds.frames.push_back({e.timestamp, e.path, std::nullopt, std::nullopt});
    rgb_stamps.push_back(e.timestamp);
  }
  if (fs::exists(folder / "calibration.txt")) ds.intrinsics = read_calibration(folder / "calibration.txt");
  if (fs::exists(folder / "depth.txt")) {
    const auto depth = read_tum_list(folder / "depth.txt");
    std::vector<double> depth_stamps;
    for (const auto& e : depth) depth_stamps.push_back(e.timestamp);
    for (const auto& m : associate_stamps(rgb_stamps, depth_stamps, options.max_dt))
      ds.frames[m.a].depth = depth[m.b].path;
  }
  if (fs::exists(folder / "groundtruth.txt")) {
    ds.groundtruth = read_tum_trajectory(folder / "groundtruth.txt");
    Trajectory frames;  // rgb stamps as an "estimate" to associate the ground truth with
    for (double s : rgb_stamps) frames.push_back(s, CameraToWorld{});
    const auto assoc = associate(*ds.groundtruth, frames, options);
    for (size_t i = 0; i < assoc.size(); ++i) ds.frames[assoc.est_index[i]].gt = assoc.gt[i];
  }
  return ds;
}

namespace {
bool is_image(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png";
}
}  // namespace

Dataset read_image_folder(const fs::path& folder) {
  if (!fs::is_directory(folder)) throw IoError(folder.string() + ": not a folder");
  std::vector<fs::path> images;
  for (const auto& e : fs::directory_iterator(folder))
    if (e.is_regular_file() && is_image(e.path())) images.push_back(e.path());
  if (images.empty()) throw IoError(folder.string() + ": no .jpg/.png images");
  std::sort(images.begin(), images.end());
  Dataset ds;
  ds.root = folder;
  for (size_t i = 0; i < images.size(); ++i) ds.frames.push_back({double(i), images[i], std::nullopt, std::nullopt});
  return ds;
}

Dataset open_dataset(const fs::path& folder, const AssociationOptions& options) {
  if (!fs::is_directory(folder)) throw IoError(folder.string() + ": not a folder");
  if (fs::exists(folder / "rgb.txt")) return read_slam_dataset(folder, options);
  if (fs::is_directory(folder / "images")) return read_image_folder(folder / "images");
  return read_image_folder(folder);
}

}  // namespace vge::io
