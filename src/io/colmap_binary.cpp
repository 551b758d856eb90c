// COLMAP's binary model (cameras.bin, images.bin, points3D.bin), the layout of
// colmap/scene/reconstruction_io.cc (COLMAP 3.x), little-endian:
//   cameras.bin   u64 count; per camera: u32 id, i32 model id, u64 width, u64 height,
//                 f64 params[model's count]
//   images.bin    u64 count; per image: u32 id, f64 qw qx qy qz, f64 tx ty tz, u32 camera id,
//                 name bytes + '\0', u64 points2D count, per point2D: f64 x, f64 y,
//                 u64 point3D id (all ones: not triangulated)
//   points3D.bin  u64 count; per point: u64 id, f64 x y z, u8 r g b, f64 error,
//                 u64 track length, per element: u32 image id, u32 point2D index
#include <bit>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>
#include <string>
#include <type_traits>

#include "io/atomic_file.h"
#include "io/colmap_binary.h"

namespace vge::io::colmap_binary {

static_assert(std::endian::native == std::endian::little, "COLMAP's binary models are little-endian");

namespace fs = std::filesystem;

namespace {

constexpr uint64_t kNoPoint3D = std::numeric_limits<uint64_t>::max();

class ByteWriter {
 public:
  template <class T>
  void put(T v) {
    static_assert(std::is_arithmetic_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void put_name(const std::string& s) {
    bytes_ += s;
    bytes_.push_back('\0');
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

// Every read is bounds-checked; a count is checked against the bytes left before anything
// is allocated for it, so a corrupt count is an error, not a huge allocation.
class ByteReader {
 public:
  explicit ByteReader(fs::path file) : file_(std::move(file)) {
    std::ifstream in(file_, std::ios::binary);
    if (!in) throw IoError(file_.string() + ": cannot open");
    bytes_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  template <class T>
  T get(const char* what) {
    T v;
    if (bytes_.size() - pos_ < sizeof v) fail(std::string("truncated: expected ") + what);
    std::memcpy(&v, bytes_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  std::string get_name() {
    const size_t end = bytes_.find('\0', pos_);
    if (end == std::string::npos) fail("truncated: image name has no terminating zero byte");
    std::string s = bytes_.substr(pos_, end - pos_);
    pos_ = end + 1;
    return s;
  }
  // A count of records at least `min_record_bytes` each.
  uint64_t get_count(const char* what, size_t min_record_bytes) {
    const auto n = get<uint64_t>(what);
    if (n > (bytes_.size() - pos_) / min_record_bytes)
      fail(std::string(what) + " " + std::to_string(n) + " is more than the file holds");
    return n;
  }
  void expect_end() const {
    if (pos_ != bytes_.size()) fail(std::to_string(bytes_.size() - pos_) + " bytes after the last record");
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw IoError(file_.string() + ": byte " + std::to_string(pos_) + ": " + what);
  }

 private:
  fs::path file_;
  std::string bytes_;
  size_t pos_ = 0;
};

}  // namespace

std::string cameras_bytes(const ColmapModel& m) {
  ByteWriter w;
  w.put<uint64_t>(m.cameras.size());
  for (const auto& c : m.cameras) {
    const int id = colmap_camera_model_id(c.model);
    if (id < 0) throw Error("camera " + std::to_string(c.id) + ": model " + c.model + " has no COLMAP binary id");
    if (int(c.params.size()) != colmap_camera_model_params(c.model))
      throw Error("camera " + std::to_string(c.id) + ": model " + c.model + " takes " +
                  std::to_string(colmap_camera_model_params(c.model)) + " parameters, got " +
                  std::to_string(c.params.size()));
    w.put<uint32_t>(c.id);
    w.put<int32_t>(id);
    w.put<uint64_t>(uint64_t(c.width));
    w.put<uint64_t>(uint64_t(c.height));
    for (double p : c.params) w.put(p);
  }
  return w.bytes();
}

std::string images_bytes(const ColmapModel& m) {
  ByteWriter w;
  w.put<uint64_t>(m.images.size());
  for (const auto& im : m.images) {
    w.put<uint32_t>(im.id);
    for (double q : quat_to_wxyz(Eigen::Quaterniond(im.pose.T.linear()))) w.put(q);
    for (int i = 0; i < 3; ++i) w.put(im.pose.T.translation()[i]);
    w.put<uint32_t>(im.camera_id);
    w.put_name(im.name);
    w.put<uint64_t>(im.points2d.size());
    for (const auto& p : im.points2d) {
      w.put(p.x);
      w.put(p.y);
      w.put<uint64_t>(p.point3d_id < 0 ? kNoPoint3D : uint64_t(p.point3d_id));
    }
  }
  return w.bytes();
}

std::string points_bytes(const ColmapModel& m) {
  ByteWriter w;
  w.put<uint64_t>(m.points.size());
  for (const auto& p : m.points) {
    w.put<uint64_t>(p.id);
    for (int i = 0; i < 3; ++i) w.put(p.xyz[i]);
    for (uint8_t c : p.rgb) w.put(c);
    w.put(p.error);
    w.put<uint64_t>(p.track.size());
    for (const auto& [image, idx] : p.track) {
      w.put<uint32_t>(image);
      w.put<uint32_t>(idx);
    }
  }
  return w.bytes();
}

std::vector<ColmapCamera> read_cameras(const fs::path& file) {
  ByteReader r(file);
  std::vector<ColmapCamera> out;
  const uint64_t n = r.get_count("camera count", 24);
  for (uint64_t i = 0; i < n; ++i) {
    ColmapCamera c;
    c.id = r.get<uint32_t>("camera id");
    const auto model_id = r.get<int32_t>("camera model id");
    const char* name = colmap_camera_model_name(model_id);
    if (!name) r.fail("unknown camera model id " + std::to_string(model_id));
    c.model = name;
    const auto w = r.get<uint64_t>("width"), h = r.get<uint64_t>("height");
    if (w > uint64_t(std::numeric_limits<int>::max()) || h > uint64_t(std::numeric_limits<int>::max()))
      r.fail("camera " + std::to_string(c.id) + ": size " + std::to_string(w) + "x" + std::to_string(h) + " is too large");
    c.width = int(w);
    c.height = int(h);
    for (int k = 0; k < colmap_camera_model_params(c.model); ++k) c.params.push_back(r.get<double>("camera parameter"));
    out.push_back(std::move(c));
  }
  r.expect_end();
  return out;
}

std::vector<ColmapImage> read_images(const fs::path& file, const std::vector<ColmapCamera>& cameras) {
  std::set<uint32_t> camera_ids;
  for (const auto& c : cameras) camera_ids.insert(c.id);
  ByteReader r(file);
  std::vector<ColmapImage> out;
  const uint64_t n = r.get_count("image count", 4 + 7 * 8 + 4 + 1 + 8);
  for (uint64_t i = 0; i < n; ++i) {
    ColmapImage im;
    im.id = r.get<uint32_t>("image id");
    double v[7];
    for (double& x : v) x = r.get<double>("pose value");
    if (Eigen::Vector4d(v[0], v[1], v[2], v[3]).norm() < kMinQuaternionNorm)
      r.fail("image " + std::to_string(im.id) + ": quaternion QW QX QY QZ is zero");
    im.pose = extrinsics_from_colmap(quat_from_wxyz(v[0], v[1], v[2], v[3]), {v[4], v[5], v[6]});
    im.camera_id = r.get<uint32_t>("camera id");
    if (!camera_ids.count(im.camera_id))
      r.fail("image " + std::to_string(im.id) + ": camera id " + std::to_string(im.camera_id) + " is not in cameras.bin");
    im.name = r.get_name();
    const uint64_t np = r.get_count("points2D count", 3 * 8);
    im.points2d.reserve(np);
    for (uint64_t k = 0; k < np; ++k) {
      ColmapPoint2D p;
      p.x = r.get<double>("point2D x");
      p.y = r.get<double>("point2D y");
      const auto id = r.get<uint64_t>("point3D id");
      if (id != kNoPoint3D && id > uint64_t(std::numeric_limits<int64_t>::max())) r.fail("point3D id out of range");
      p.point3d_id = id == kNoPoint3D ? -1 : int64_t(id);
      im.points2d.push_back(p);
    }
    out.push_back(std::move(im));
  }
  r.expect_end();
  return out;
}

std::vector<ColmapPoint3D> read_points(const fs::path& file) {
  ByteReader r(file);
  std::vector<ColmapPoint3D> out;
  const uint64_t n = r.get_count("point count", 8 + 3 * 8 + 3 + 8 + 8);
  for (uint64_t i = 0; i < n; ++i) {
    ColmapPoint3D p;
    p.id = r.get<uint64_t>("point3D id");
    for (int k = 0; k < 3; ++k) p.xyz[k] = r.get<double>("point coordinate");
    for (auto& c : p.rgb) c = r.get<uint8_t>("colour");
    p.error = r.get<double>("error");
    const uint64_t nt = r.get_count("track length", 8);
    p.track.reserve(nt);
    for (uint64_t k = 0; k < nt; ++k) {
      const auto image = r.get<uint32_t>("track image id");
      p.track.emplace_back(image, r.get<uint32_t>("track point2D index"));
    }
    out.push_back(std::move(p));
  }
  r.expect_end();
  return out;
}

}  // namespace vge::io::colmap_binary
