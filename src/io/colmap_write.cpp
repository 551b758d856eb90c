#include <algorithm>
#include <cstdio>
#include <numeric>
#include <string>

#include "io/atomic_file.h"
#include "io/colmap.h"
#include "io/colmap_binary.h"

namespace vge::io {

namespace fs = std::filesystem;

namespace {

// %.17g: doubles survive the text round trip bit for bit.
void append(std::string& s, double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, " %.17g", v);
  s += buf;
}

std::string cameras_text(const ColmapModel& m) {
  std::string s = "# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n";
  s += "# Number of cameras: " + std::to_string(m.cameras.size()) + "\n";
  for (const auto& c : m.cameras) {
    s += std::to_string(c.id) + " " + c.model + " " + std::to_string(c.width) + " " + std::to_string(c.height);
    for (double p : c.params) append(s, p);
    s += "\n";
  }
  return s;
}

std::string images_text(const ColmapModel& m) {
  std::string s =
      "# Image list with two lines of data per image:\n"
      "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
      "#   POINTS2D[] as (X, Y, POINT3D_ID)\n";
  s += "# Number of images: " + std::to_string(m.images.size()) + "\n";
  for (const auto& im : m.images) {
    s += std::to_string(im.id);
    for (double q : quat_to_wxyz(Eigen::Quaterniond(im.pose.T.linear()))) append(s, q);
    for (int i = 0; i < 3; ++i) append(s, im.pose.T.translation()[i]);
    s += " " + std::to_string(im.camera_id) + " " + im.name + "\n";
    for (size_t i = 0; i < im.points2d.size(); ++i) {
      const auto& p = im.points2d[i];
      if (i) s += " ";
      char buf[96];
      std::snprintf(buf, sizeof buf, "%.17g %.17g %lld", p.x, p.y, static_cast<long long>(p.point3d_id));
      s += buf;
    }
    s += "\n";
  }
  return s;
}

std::string points_text(const ColmapModel& m) {
  std::string s =
      "# 3D point list with one line of data per point:\n"
      "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n";
  s += "# Number of points: " + std::to_string(m.points.size()) + "\n";
  for (const auto& p : m.points) {
    s += std::to_string(p.id);
    for (int i = 0; i < 3; ++i) append(s, p.xyz[i]);
    for (int c = 0; c < 3; ++c) s += " " + std::to_string(p.rgb[c]);
    append(s, p.error);
    for (const auto& [image, idx] : p.track) s += " " + std::to_string(image) + " " + std::to_string(idx);
    s += "\n";
  }
  return s;
}

}  // namespace

void write_colmap_model(const fs::path& folder, const ColmapModel& model, bool overwrite, ColmapFormat format) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw IoError(folder.string() + ": cannot create folder: " + ec.message());
  if (format != ColmapFormat::Binary) {
    write_file_atomic(folder / "cameras.txt", cameras_text(model), overwrite);
    write_file_atomic(folder / "images.txt", images_text(model), overwrite);
    write_file_atomic(folder / "points3D.txt", points_text(model), overwrite);
  }
  if (format != ColmapFormat::Text) {
    write_file_atomic(folder / "cameras.bin", colmap_binary::cameras_bytes(model), overwrite);
    write_file_atomic(folder / "images.bin", colmap_binary::images_bytes(model), overwrite);
    write_file_atomic(folder / "points3D.bin", colmap_binary::points_bytes(model), overwrite);
  }
}

namespace {

// One PINHOLE camera per distinct image size, the mean of its frames' intrinsics;
// camera_of[i] receives frame i's camera id.
std::vector<ColmapCamera> shared_cameras(const std::vector<ColmapExportFrame>& frames, std::vector<uint32_t>& camera_of) {
  std::vector<ColmapCamera> cams;
  std::vector<int> members;
  for (const auto& f : frames) {
    size_t c = 0;
    while (c < cams.size() && (cams[c].width != f.width || cams[c].height != f.height)) ++c;
    if (c == cams.size()) {
      cams.push_back({uint32_t(c + 1), "PINHOLE", f.width, f.height, {0, 0, 0, 0}});
      members.push_back(0);
    }
    const double p[4] = {f.intrinsics.fx, f.intrinsics.fy, f.intrinsics.cx, f.intrinsics.cy};
    for (int k = 0; k < 4; ++k) cams[c].params[size_t(k)] += p[k];
    ++members[c];
    camera_of.push_back(cams[c].id);
  }
  for (size_t c = 0; c < cams.size(); ++c)
    for (double& v : cams[c].params) v /= members[c];
  return cams;
}

}  // namespace

ColmapModel make_colmap_model(const std::vector<ColmapExportFrame>& frames, const PointCloud& cloud, bool shared_camera) {
  ColmapModel m;
  std::vector<uint32_t> camera_of;
  if (shared_camera) m.cameras = shared_cameras(frames, camera_of);
  for (size_t i = 0; i < frames.size(); ++i) {
    const auto& f = frames[i];
    const auto id = uint32_t(i + 1);
    if (!shared_camera) {
      m.cameras.push_back({id, "PINHOLE", f.width, f.height,
                           {f.intrinsics.fx, f.intrinsics.fy, f.intrinsics.cx, f.intrinsics.cy}});
      camera_of.push_back(id);
    }
    m.images.push_back({id, to_world_to_camera(f.pose), camera_of[i], f.name, {}});
  }
  for (size_t i = 0; i < cloud.size(); ++i) {
    ColmapPoint3D p;
    p.id = i + 1;
    p.xyz = cloud.xyz[i].cast<double>();
    if (!cloud.rgb.empty()) p.rgb = cloud.rgb[i];
    m.points.push_back(std::move(p));
  }
  return m;
}

Trajectory colmap_trajectory(const ColmapModel& model, std::vector<std::string>* names) {
  std::vector<size_t> order(model.images.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return model.images[a].name < model.images[b].name; });
  Trajectory t;
  if (names) names->clear();
  for (size_t k = 0; k < order.size(); ++k) {
    const auto& im = model.images[order[k]];
    t.push_back(double(k), to_camera_to_world(im.pose));
    if (names) names->push_back(im.name);
  }
  return t;
}

}  // namespace vge::io
