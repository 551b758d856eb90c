#include <string>

#include "io/atomic_file.h"
#include "io/colmap.h"
#include "io/colmap_binary.h"
#include "io/dataset_text_lines.h"

namespace vge::io {

namespace fs = std::filesystem;

namespace {

// The characters std::istream's >> skips (TextLines::fields splits on them).
constexpr const char* kFieldSpace = " \t\n\v\f\r";

std::vector<ColmapCamera> read_cameras(const fs::path& file) {
  TextLines lines(file);
  std::vector<ColmapCamera> out;
  while (lines.next()) {
    const auto f = lines.fields();
    if (f.size() < 4) lines.fail("expected 'CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]', got '" + lines.line() + "'");
    ColmapCamera c;
    c.id = uint32_t(lines.to_int(f[0], "camera id"));
    c.model = f[1];
    c.width = int(lines.to_int(f[2], "width"));
    c.height = int(lines.to_int(f[3], "height"));
    for (size_t i = 4; i < f.size(); ++i) c.params.push_back(lines.to_double(f[i], "camera parameter"));
    const int want = colmap_camera_model_params(c.model);
    if (want >= 0 && int(c.params.size()) != want)
      lines.fail("camera model " + c.model + " takes " + std::to_string(want) + " parameters, got " +
                 std::to_string(c.params.size()));
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<ColmapImage> read_images(const fs::path& file, const std::vector<ColmapCamera>& cameras) {
  TextLines lines(file);
  std::vector<ColmapImage> out;
  while (lines.next()) {
    const auto f = lines.fields();
    if (f.size() < 10)
      lines.fail("expected 'IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME', got '" + lines.line() + "'");
    ColmapImage im;
    im.id = uint32_t(lines.to_int(f[0], "image id"));
    double v[7];
    for (int i = 0; i < 7; ++i) v[i] = lines.to_double(f[1 + i], "pose value");
    if (Eigen::Vector4d(v[0], v[1], v[2], v[3]).norm() < kMinQuaternionNorm) lines.fail("quaternion QW QX QY QZ is zero");
    im.pose = extrinsics_from_colmap(quat_from_wxyz(v[0], v[1], v[2], v[3]), {v[4], v[5], v[6]});
    im.camera_id = uint32_t(lines.to_int(f[8], "camera id"));
    bool known = false;
    for (const auto& c : cameras) known = known || c.id == im.camera_id;
    if (!known) lines.fail("camera id " + f[8] + " is not in cameras.txt");
    // The name is the rest of the line: it may contain spaces. Fields are split on what
    // fields() splits on (any isspace character, \v and \f too), or the 10th field found
    // there could be missing here.
    const std::string& line = lines.line();
    size_t pos = 0;
    for (int k = 0; k < 9; ++k) {
      pos = line.find_first_not_of(kFieldSpace, pos);
      pos = line.find_first_of(kFieldSpace, pos);
    }
    im.name = line.substr(line.find_first_not_of(kFieldSpace, pos));
    im.name.erase(im.name.find_last_not_of(kFieldSpace) + 1);
    // The POINTS2D line always follows, even when empty.
    if (!lines.next_raw()) lines.fail("image " + std::to_string(im.id) + " has no POINTS2D line");
    const auto p = lines.fields();
    if (p.size() % 3 != 0) lines.fail("POINTS2D line must hold 'X Y POINT3D_ID' triples");
    for (size_t i = 0; i < p.size(); i += 3)
      im.points2d.push_back({lines.to_double(p[i], "x"), lines.to_double(p[i + 1], "y"),
                             int64_t(lines.to_int(p[i + 2], "point3D id"))});
    out.push_back(std::move(im));
  }
  return out;
}

std::vector<ColmapPoint3D> read_points(const fs::path& file) {
  TextLines lines(file);
  std::vector<ColmapPoint3D> out;
  while (lines.next()) {
    const auto f = lines.fields();
    if (f.size() < 8 || (f.size() - 8) % 2 != 0)
      lines.fail("expected 'POINT3D_ID X Y Z R G B ERROR TRACK[]', got '" + lines.line() + "'");
    ColmapPoint3D p;
    p.id = uint64_t(lines.to_int(f[0], "point id"));
    p.xyz = {lines.to_double(f[1], "x"), lines.to_double(f[2], "y"), lines.to_double(f[3], "z")};
    for (int c = 0; c < 3; ++c) {
      const auto v = lines.to_int(f[4 + c], "colour");
      if (v < 0 || v > 255) lines.fail("colour " + f[4 + c] + " is outside 0..255");
      p.rgb[c] = uint8_t(v);
    }
    p.error = lines.to_double(f[7], "error");
    for (size_t i = 8; i < f.size(); i += 2)
      p.track.emplace_back(uint32_t(lines.to_int(f[i], "image id")), uint32_t(lines.to_int(f[i + 1], "point2D index")));
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace

namespace {

ColmapModel read_model_files(const fs::path& folder, bool binary) {
  if (!fs::is_directory(folder)) throw IoError(folder.string() + ": not a COLMAP model folder");
  const std::string ext = binary ? ".bin" : ".txt";
  ColmapModel m;
  m.cameras = binary ? colmap_binary::read_cameras(folder / "cameras.bin") : read_cameras(folder / "cameras.txt");
  m.images = binary ? colmap_binary::read_images(folder / "images.bin", m.cameras)
                    : read_images(folder / "images.txt", m.cameras);
  const fs::path points = folder / ("points3D" + ext);
  if (fs::exists(points)) m.points = binary ? colmap_binary::read_points(points) : read_points(points);
  return m;
}

}  // namespace

ColmapModel read_colmap_model_text(const fs::path& folder) { return read_model_files(folder, false); }
ColmapModel read_colmap_model_binary(const fs::path& folder) { return read_model_files(folder, true); }

ColmapModel read_colmap_model(const fs::path& folder) {
  std::error_code ec;
  const bool binary = fs::exists(folder / "cameras.bin", ec) && fs::exists(folder / "images.bin", ec);
  return read_model_files(folder, binary);
}

}  // namespace vge::io
