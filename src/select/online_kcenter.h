#pragma once
// Online metric k-center for live cameras: frames arrive one at a time and only O(k)
// embeddings are ever kept. The doubling algorithm (Charikar, Chekuri, Feder, Motwani,
// "Incremental clustering and dynamic information retrieval", STOC 1997):
//   - centres C stay pairwise >= 2r apart; a frame within 2r of C is absorbed, else it
//     becomes a centre (exact duplicates of a centre are always absorbed);
//   - when C has k+1 centres they certify OPT >= r (two of k+1 points 2r apart share an
//     optimal centre); then r doubles (the first time: r = half their closest pair
//     distance, then doubled) and C is thinned to a maximal subset pairwise >= 2r apart,
//     each dropped centre being within 2r of a kept one. Repeat while |C| = k+1.
// Every frame seen stays within radius_bound() of C (tracked from the actual absorption
// and merge distances, and at most 4r), and OPT >= lower_bound() (= r/2 after a merge),
// so the radius is at most 8 x optimal.
// After the thinning C may hold fewer than k frames. finish() tops it up to k with a
// bounded reserve of the k frames that were farthest from C when absorbed (or dropped),
// farthest-first against the final C, then the lowest unused indices: exactly min(k, n)
// distinct frames. Adding centres never increases the covering radius.
#include <cstdint>
#include <span>
#include <vector>

namespace vge::select {

class OnlineKCenter {
 public:
  OnlineKCenter(int64_t k, int64_t dim);

  // The next frame of the stream; returns its index (0, 1, 2, ...).
  int64_t add(std::span<const float> x);

  struct Result {
    std::vector<int64_t> indices;  // ascending, min(k, frames seen) distinct frames
    int64_t kept = 0;              // centres the doubling algorithm itself kept (<= k)
    double radius_bound = 0;       // every frame seen is within this of the centres
    double lower_bound = 0;        // the optimal k-center radius is at least this
    int merges = 0;                // doublings of r
    int64_t peak_held = 0;         // most embeddings held at once (<= 2k + 1)
  };
  Result finish() const;

  int64_t frames_seen() const { return seen_; }
  // Embeddings held right now (centres + reserve): never more than 2k + 1.
  int64_t embeddings_held() const { return int64_t(centres_.size() + reserve_.size()); }

 private:
  struct Point {
    int64_t index;
    std::vector<float> x;
    double dist = 0;  // reserve: distance to C when it entered the reserve
  };
  double nearest(std::span<const float> x, size_t* which = nullptr) const;
  void offer_reserve(Point p);
  void merge();

  int64_t k_, dim_;
  int64_t seen_ = 0;
  double r_ = 0;             // 0 until the first merge: only exact duplicates are absorbed
  double bound_ = 0;         // coverage radius bound of everything seen
  double lower_ = 0;
  int merges_ = 0;
  int64_t peak_held_ = 0;
  std::vector<Point> centres_;
  std::vector<Point> reserve_;  // at most k, the farthest absorbed / dropped frames
};

}  // namespace vge::select
