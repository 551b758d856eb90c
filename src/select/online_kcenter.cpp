#include "select/online_kcenter.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "select/embeddings.h"
#include "vggt_edge/error.h"

namespace vge::select {

OnlineKCenter::OnlineKCenter(int64_t k, int64_t dim) : k_(k), dim_(dim) {
  if (k < 1) throw Error("online-kcenter: k = " + std::to_string(k) + " must be >= 1");
  if (dim < 1) throw Error("online-kcenter: embedding dimension must be >= 1");
}

double OnlineKCenter::nearest(std::span<const float> x, size_t* which) const {
  double best = std::numeric_limits<double>::infinity();
  for (size_t c = 0; c < centres_.size(); ++c) {
    const double d = squared_distance(x.data(), centres_[c].x.data(), dim_);
    if (d < best) {
      best = d;
      if (which) *which = c;
    }
  }
  return std::sqrt(best);
}

// Keeps the k farthest candidates (by distance to C at the time they were offered).
void OnlineKCenter::offer_reserve(Point p) {
  if (int64_t(reserve_.size()) < k_) {
    reserve_.push_back(std::move(p));
    return;
  }
  auto weakest = std::min_element(reserve_.begin(), reserve_.end(),
                                  [](const Point& a, const Point& b) { return a.dist < b.dist; });
  if (p.dist > weakest->dist) *weakest = std::move(p);
}

int64_t OnlineKCenter::add(std::span<const float> x) {
  const int64_t index = seen_;
  if (int64_t(x.size()) != dim_)
    throw Error("online-kcenter: frame " + std::to_string(index) + " has " + std::to_string(x.size()) +
                " values, expected " + std::to_string(dim_));
  ++seen_;
  const double d = nearest(x);
  // Absorb: exact duplicates always, otherwise frames within 2r of a centre.
  if (d == 0 || (r_ > 0 && d < 2 * r_)) {
    bound_ = std::max(bound_, d);
    if (d > 0) offer_reserve({index, {x.begin(), x.end()}, d});
    peak_held_ = std::max(peak_held_, embeddings_held());
    return index;
  }
  centres_.push_back({index, {x.begin(), x.end()}, 0});
  peak_held_ = std::max(peak_held_, embeddings_held());
  while (int64_t(centres_.size()) > k_) merge();
  return index;
}

void OnlineKCenter::merge() {
  // k+1 centres pairwise >= 2r apart certify OPT >= r. Before the first merge r is 0:
  // use their closest pair (distinct frames, so > 0): pairwise >= 2 * (closest / 2).
  if (merges_ == 0) {
    double closest = std::numeric_limits<double>::infinity();
    for (size_t a = 0; a < centres_.size(); ++a)
      for (size_t b = a + 1; b < centres_.size(); ++b)
        closest = std::min(closest, std::sqrt(squared_distance(centres_[a].x.data(), centres_[b].x.data(), dim_)));
    r_ = closest / 2;
  }
  lower_ = std::max(lower_, r_);
  r_ *= 2;
  ++merges_;
  // Greedy maximal subset pairwise >= 2r apart, in arrival order (the oldest centres stay).
  std::vector<Point> kept;
  double moved = 0;
  for (Point& c : centres_) {
    double d = std::numeric_limits<double>::infinity();
    for (const Point& q : kept) d = std::min(d, std::sqrt(squared_distance(c.x.data(), q.x.data(), dim_)));
    if (d >= 2 * r_) {
      kept.push_back(std::move(c));
    } else {
      moved = std::max(moved, d);
      c.dist = d;
      offer_reserve(std::move(c));
    }
  }
  centres_ = std::move(kept);
  // Frames covered by a dropped centre are now up to `moved` farther from C.
  bound_ += moved;
}

OnlineKCenter::Result OnlineKCenter::finish() const {
  Result r;
  r.kept = int64_t(centres_.size());
  r.radius_bound = bound_;
  r.lower_bound = lower_;
  r.merges = merges_;
  r.peak_held = peak_held_;
  std::vector<int64_t> chosen;
  for (const Point& c : centres_) chosen.push_back(c.index);
  // Top up farthest-first from the reserve against the final centres.
  std::vector<const Point*> cand;
  for (const Point& p : reserve_) cand.push_back(&p);
  std::vector<double> dist(cand.size());
  for (size_t i = 0; i < cand.size(); ++i) dist[i] = nearest(cand[i]->x);
  const int64_t want = std::min(k_, seen_);
  while (int64_t(chosen.size()) < want && !cand.empty()) {
    size_t best = 0;
    for (size_t i = 1; i < cand.size(); ++i)
      if (dist[i] > dist[best] || (dist[i] == dist[best] && cand[i]->index < cand[best]->index)) best = i;
    const Point* p = cand[best];
    chosen.push_back(p->index);
    cand.erase(cand.begin() + std::ptrdiff_t(best));
    dist.erase(dist.begin() + std::ptrdiff_t(best));
    for (size_t i = 0; i < cand.size(); ++i)
      dist[i] = std::min(dist[i], std::sqrt(squared_distance(cand[i]->x.data(), p->x.data(), dim_)));
  }
  // Still short (duplicates were absorbed without a reserve entry): any unused frames.
  std::sort(chosen.begin(), chosen.end());
  for (int64_t i = 0; int64_t(chosen.size()) < want; ++i)
    if (!std::binary_search(chosen.begin(), chosen.end(), i)) {
      chosen.insert(std::lower_bound(chosen.begin(), chosen.end(), i), i);
    }
  r.indices = std::move(chosen);
  return r;
}

}  // namespace vge::select
