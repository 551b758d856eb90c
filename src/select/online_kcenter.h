#pragma once
// Online metric k-center for live cameras: frames arrive one at a time and at most 2k + 1
// embeddings are ever held. The doubling algorithm (Charikar, Chekuri, Feder, Motwani,
// "Incremental clustering and dynamic information retrieval", STOC 1997), with three changes
// that keep k diverse centres when distances saturate (issue 17: the classic version kept a
// single centre in 11 of 29 sweep cells):
//   - the core C stays pairwise >= 2r apart; a frame within 2r of a held centre is absorbed,
//     else it joins C. When C has k+1 frames they certify OPT >= r, r grows by `growth`
//     (default 1.5, not 2; the first time r = half the closest pair), and C is thinned to a
//     maximal subset pairwise >= 2r, every dropped centre within 2r of a kept one;
//   - the thinning never leaves fewer than ceil(k/2) held centres: the dropped centres
//     farthest from the kept ones stay as "extras". Extras absorb frames like C but certify
//     nothing; one is released (into its nearest core centre) whenever C grows, so
//     |C| + |extras| <= k;
//   - the reserve (k - |extras| frames, for finish's top-up) keeps the most spread-out of
//     the absorbed and released frames: a newcomer replaces the member nearest to the rest
//     when it is itself farther from them.
// Each held centre carries `cover`, a bound on the distance of every frame it stands for;
// absorbing at distance d raises it to d, releasing or dropping c into c' at distance d raises
// c'.cover to c.cover + d. radius_bound() = max cover, so every frame seen is within it.
// Worst-case ratio. Let r_i be r after the i-th thinning (r_i = growth * r_{i-1}) and m the
// last one. Within phase i a frame is absorbed within 2 r_i of a held centre; a centre the
// thinning drops is within 2 r_i of a kept one; an extra released later is within 2 r_i of
// C (it was at the thinning, and C only grows until the next one). A frame's chain of
// hand-overs thus adds at most 4 r_i in phase i: cover <= 4 (r_m + r_{m-1} + ...) <=
// 4 r_m g / (g - 1) with g = growth. The k+1 core frames at the m-th thinning were pairwise
// >= 2 r_{m-1} apart, so two share an optimal centre: OPT >= r_{m-1} = r_m / g. Hence
//   radius <= radius_bound <= 4 g^2 / (g - 1) x OPT   (18 at g = 1.5, 16 at g = 2),
// and lower_bound() (the best such certificate, half the closest core pair) lets each run
// report its own, usually far smaller, ratio. finish() adds centres, which never raises it.
#include <cstdint>
#include <span>
#include <vector>

namespace vge::select {

class OnlineKCenter {
 public:
  static constexpr double kDefaultGrowth = 1.5;
  OnlineKCenter(int64_t k, int64_t dim, double growth = kDefaultGrowth);

  // The next frame of the stream; returns its index (0, 1, 2, ...).
  int64_t add(std::span<const float> x);

  struct Result {
    std::vector<int64_t> indices;  // ascending, min(k, frames seen) distinct frames
    int64_t kept = 0;              // held centres (core + extras) before the top-up (<= k)
    int64_t core = 0;              // of which the certified core
    double radius_bound = 0;       // every frame seen is within this of the held centres
    double lower_bound = 0;        // the optimal k-center radius is at least this
    double worst_case_ratio = 0;   // 4 g^2 / (g - 1): radius_bound <= it x OPT, always
    int merges = 0;                // thinnings (r grown by `growth`)
    int64_t peak_held = 0;         // most embeddings held at once (<= 2k + 1)
  };
  Result finish() const;

  int64_t frames_seen() const { return seen_; }
  int64_t embeddings_held() const { return int64_t(core_.size() + extras_.size() + reserve_.size()); }

 private:
  struct Point {
    int64_t index;
    std::vector<float> x;
    double cover = 0;  // held: bound on the distance of the frames it stands for
    double score = 0;  // reserve: distance to the nearest other held or reserve frame
  };
  double distance(const Point& a, std::span<const float> x) const;
  Point* nearest_held(std::span<const float> x, double* d);
  void offer_reserve(Point p);
  void rescore_reserve();
  void trim_reserve();
  void release_extra();
  void merge();

  int64_t k_, dim_;
  double growth_;
  int64_t seen_ = 0;
  double r_ = 0;  // 0 until the first merge: only exact duplicates are absorbed
  double lower_ = 0;
  int merges_ = 0;
  int64_t peak_held_ = 0;
  std::vector<Point> core_, extras_, reserve_;
};

}  // namespace vge::select
