#pragma once
// k-center along the sequence: the distance between frames i < j is the length of the
// path the embedding walks from i to j, frame by frame,
//   s_0 = 0,   s_{t+1} = s_t + ||x_{t+1} - x_t|| + floor,     d_path(i, j) = |s_i - s_j|,
// with floor = kPathFloor x the mean step, so a stretch the embedding sees as still
// (a textureless wall, a stopped camera that still turns) keeps some weight.
//
// Why: weight-free (and, less so, DINO) embedding distances are informative between
// neighbouring frames but saturate within a few frames, so farthest-first on them picks
// among near-ties and bunches on appearance outliers (measured in issue 17: rank
// correlation with ground-truth pose distance 0.06-0.7). Pose distance is bounded by the
// pose path between the frames (triangle inequality), and locally embedding steps track
// pose steps, so covering the sequence in path length covers it in pose. It cannot ignore
// time: every frame's path neighbours are its time neighbours, and a run of frames the
// embedding sees changing gets more centres.
//
// In one dimension k-center is solved exactly (not 2-approximately, as farthest-first
// does): for a radius r, the greedy cover from the left (place each centre at the last
// frame within r of the first uncovered one) uses the fewest centres, so bisection on r
// finds the optimum; the centres are then moved, where the radius allows, to their
// cluster's median, which lowers the mean distance to the nearest centre.
#include <cstdint>
#include <span>
#include <vector>

#include "select/embeddings.h"

namespace vge::select {

// Of the mean step (the mean, not the median, so a live stream can compute it as it goes).
// 0, 0.5 and 1 measured alike on three posed sequences and their even/odd halves (README,
// *Selection*): the floor guards against an embedding blind to real motion, not a tuned value.
constexpr double kPathFloor = 0.5;

// s_0..s_{n-1}, non-decreasing (n = e.n; empty for n = 0).
std::vector<double> path_coordinates(const Embeddings& e);
double path_floor(double mean_step);

// A live stream's walked distance W_t = sum of the steps so far (O(1) state, one embedding
// held); s_t = W_t + floor x t, and the floor needs the mean step, known only at the end.
class PathWalker {
 public:
  double add(std::span<const float> x);  // W of this frame
 private:
  std::vector<float> previous_;
  double walked_ = 0;
};

struct PathKCenterResult {
  std::vector<int64_t> indices;  // ascending, exactly k distinct frames
  double radius = 0;             // max_i min_c |s_i - s_c|
  double mean = 0;               // mean_i min_c |s_i - s_c|
  double path_length = 0;        // s_{n-1}
};

// Requires s non-decreasing and 1 <= k <= s.size().
PathKCenterResult kcenter_on_path(std::span<const double> s, int64_t k);

// Online k-center on the path, for live cameras: the path is one-dimensional and only grows,
// so instead of the general doubling algorithm (select/online_kcenter.h, 8-18x in the worst
// case) a sketch of it suffices. It holds kSketchPerCentre x k frames' (index, W) (no
// embeddings), thinned by dropping the interior frame whose two gaps are shortest together
// (in s with the floor so far), so gaps stay within ~2x of even. s is formed with the final
// floor at finish(), so with nothing dropped the result is the offline one exactly. finish() solves k-center exactly over the
// sketch, counting every gap as if frames filled it (the unheld frames lie in gaps): each
// covered span reaches the same radius on both sides, so with gaps of at most g the result
// is within r_opt + g of the optimum, g ~ 2 s_n / (kSketchPerCentre k) ~ r_opt / 2.
class OnlinePathKCenter {
 public:
  static constexpr int64_t kSketchPerCentre = 8;
  explicit OnlinePathKCenter(int64_t k);
  void add(double walked);  // the next frame's walked distance W (non-decreasing)
  std::vector<int64_t> finish() const;  // min(k, frames seen) frames, ascending
  int64_t frames_seen() const { return seen_; }
  int64_t held() const { return int64_t(sketch_.size()); }

 private:
  struct Mark {
    int64_t index;
    double walked;
  };
  double s_of(const Mark& m, double floor) const { return m.walked + floor * double(m.index); }
  double floor_now() const;
  int64_t k_, capacity_, seen_ = 0;
  std::vector<Mark> sketch_;
};

// Covering radius and mean of `chosen` (any order) in path distance.
void path_coverage(std::span<const double> s, std::span<const int64_t> chosen, double* radius, double* mean);

}  // namespace vge::select
