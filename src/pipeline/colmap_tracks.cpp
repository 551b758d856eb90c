#include "pipeline/colmap_tracks.h"

#include <cmath>
#include <limits>
#include <optional>

namespace vge::pipeline {

namespace {

// Where a world point lands in a frame's model pixels, and its depth there.
struct Projection {
  double x, y, z;
};
std::optional<Projection> project(const model::Camera& cam, const Eigen::Vector3d& X) {
  const Eigen::Vector3d c = cam.extrinsic.leftCols<3>() * X + cam.extrinsic.col(3);
  if (!(c.z() > 0)) return std::nullopt;
  const Eigen::Vector3d p = cam.intrinsic * c;
  return Projection{p.x() / p.z(), p.y() / p.z(), c.z()};
}

Eigen::Vector3d point_at(const PointMaps& maps, int64_t s, int64_t y, int64_t x) {
  const float* p = maps.point(s, y, x);
  return {p[0], p[1], p[2]};
}

// Per frame, which cell x cell blocks already hold an observation.
class CellGrid {
 public:
  CellGrid(int64_t S, int64_t H, int64_t W, int cell)
      : cell_(cell), cols_((W + cell - 1) / cell), rows_((H + cell - 1) / cell), taken_(size_t(S * cols_ * rows_)) {}
  int64_t cols() const { return cols_; }
  int64_t rows() const { return rows_; }
  int cell() const { return cell_; }
  bool taken(int64_t s, int64_t x, int64_t y) const { return taken_[index(s, x, y)]; }
  void take(int64_t s, int64_t x, int64_t y) { taken_[index(s, x, y)] = true; }

 private:
  size_t index(int64_t s, int64_t x, int64_t y) const { return size_t((s * rows_ + y / cell_) * cols_ + x / cell_); }
  int cell_;
  int64_t cols_, rows_;
  std::vector<bool> taken_;
};

struct Pixel {
  int64_t x = -1, y = -1;
};

// The most confident usable pixel of a block, inside the frame's image content.
std::optional<Pixel> seed_of_block(const PointMaps& maps, int64_t s, int64_t bx, int64_t by, const PixelRect& rect,
                                   const PointMapMatching& m) {
  std::optional<Pixel> best;
  float best_conf = -std::numeric_limits<float>::infinity();
  for (int64_t y = std::max(by * m.cell, rect.y0); y < std::min((by + 1) * m.cell, rect.y1); ++y)
    for (int64_t x = std::max(bx * m.cell, rect.x0); x < std::min((bx + 1) * m.cell, rect.x1); ++x)
      if (maps.usable(s, y, x, m.min_confidence) && maps.confidence(s, y, x) > best_conf) {
        best_conf = maps.confidence(s, y, x);
        best = Pixel{x, y};
      }
  return best;
}

// In frame j, the usable pixel near X's projection whose own point is closest to X, if
// it is within max_gap of the depth.
std::optional<Pixel> match_in_frame(const PointMaps& maps, int64_t j, const FrameGeometry& f, const PixelRect& rect,
                                    const Eigen::Vector3d& X, const PointMapMatching& m) {
  const auto p = project(f.model_camera, X);
  if (!p) return std::nullopt;
  // Only a projection near the frame can match; anything else (far outside, or not finite
  // from a degenerate predicted camera) is rejected before it is rounded to an integer.
  const double r = double(m.search_radius) + 1;
  if (!(p->x >= double(rect.x0) - r && p->x <= double(rect.x1) + r && p->y >= double(rect.y0) - r &&
        p->y <= double(rect.y1) + r))
    return std::nullopt;
  const int64_t cx = std::lround(p->x), cy = std::lround(p->y);
  std::optional<Pixel> best;
  double best_gap = m.max_gap * p->z;
  for (int64_t y = std::max(cy - m.search_radius, rect.y0); y <= std::min(cy + m.search_radius, rect.y1 - 1); ++y)
    for (int64_t x = std::max(cx - m.search_radius, rect.x0); x <= std::min(cx + m.search_radius, rect.x1 - 1); ++x) {
      if (!maps.usable(j, y, x, m.min_confidence)) continue;
      const double gap = (point_at(maps, j, y, x) - X).norm();
      if (gap <= best_gap) {
        best_gap = gap;
        best = Pixel{x, y};
      }
    }
  return best;
}

}  // namespace

std::vector<SceneTrack> tracks_from_point_maps(const PointMaps& maps, const io::ImageBatch& batch,
                                               const std::vector<FrameGeometry>& frames, const PointMapMatching& m) {
  std::vector<PixelRect> rects;
  for (const auto& f : frames) rects.push_back(content_rect(f.transform, maps.H, maps.W));
  CellGrid grid(maps.S, maps.H, maps.W, m.cell);
  std::vector<SceneTrack> tracks;
  // Frames in order: a block that already observes an earlier frame's point seeds no new one.
  for (int64_t i = 0; i < maps.S; ++i)
    for (int64_t by = 0; by < grid.rows(); ++by)
      for (int64_t bx = 0; bx < grid.cols(); ++bx) {
        if (grid.taken(i, bx * m.cell, by * m.cell)) continue;
        const auto seed = seed_of_block(maps, i, bx, by, rects[size_t(i)], m);
        if (!seed) continue;
        grid.take(i, seed->x, seed->y);
        const Eigen::Vector3d X = point_at(maps, i, seed->y, seed->x);
        SceneTrack t;
        t.views.push_back({i, double(seed->x), double(seed->y)});
        Eigen::Vector3d sum = X;
        for (int64_t j = 0; j < maps.S; ++j) {
          if (j == i) continue;
          const auto q = match_in_frame(maps, j, frames[size_t(j)], rects[size_t(j)], X, m);
          if (!q || grid.taken(j, q->x, q->y)) continue;
          grid.take(j, q->x, q->y);
          t.views.push_back({j, double(q->x), double(q->y)});
          sum += point_at(maps, j, q->y, q->x);
        }
        if (t.views.size() < 2) continue;
        t.xyz = sum / double(t.views.size());
        t.rgb = pixel_rgb(batch, i, seed->y, seed->x);
        tracks.push_back(std::move(t));
      }
  return tracks;
}

std::vector<SceneTrack> tracks_from_track_head(const model::VggtOutputs& out, const PointMaps& maps,
                                               const io::ImageBatch& batch, const std::vector<FrameGeometry>& frames,
                                               double min_visibility) {
  std::vector<SceneTrack> tracks;
  if (out.N <= 0 || out.track.size() != size_t(out.S * out.N * 2) || out.vis.size() != size_t(out.S * out.N))
    return tracks;
  for (int64_t n = 0; n < out.N; ++n) {
    SceneTrack t;
    for (int64_t s = 0; s < out.S; ++s) {
      const size_t i = size_t(s * out.N + n);
      const double x = out.track[2 * i], y = out.track[2 * i + 1];
      const PixelRect rect = content_rect(frames[size_t(s)].transform, maps.H, maps.W);
      // A track far off the frame (or not finite) is no observation: checked before rounding.
      const bool near_frame = std::abs(x) < 1e9 && std::abs(y) < 1e9;
      const int64_t px = near_frame ? std::lround(x) : -1, py = near_frame ? std::lround(y) : -1;
      if (!(out.vis[i] >= min_visibility) || !rect.contains(px, py)) {
        if (s == 0) break;  // the query frame's own position must be usable: it gives the 3D point
        continue;
      }
      if (s == 0) {
        // The point is that pixel's, so the pixel is its observation in the query frame.
        if (!maps.usable(0, py, px, -std::numeric_limits<double>::infinity())) break;
        t.xyz = point_at(maps, 0, py, px);
        t.rgb = pixel_rgb(batch, 0, py, px);
        t.views.push_back({0, double(px), double(py)});
        continue;
      }
      t.views.push_back({s, x, y});
    }
    if (t.views.size() >= 2 && t.views[0].frame == 0) tracks.push_back(std::move(t));
  }
  return tracks;
}

}  // namespace vge::pipeline
