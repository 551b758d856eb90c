#include "select/online_kcenter.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "select/embeddings.h"
#include "vggt_edge/error.h"

namespace vge::select {

OnlineKCenter::OnlineKCenter(int64_t k, int64_t dim, double growth) : k_(k), dim_(dim), growth_(growth) {
  if (k < 1) throw Error("online-kcenter: k = " + std::to_string(k) + " must be >= 1");
  if (dim < 1) throw Error("online-kcenter: embedding dimension must be >= 1");
  if (!(growth > 1)) throw Error("online-kcenter: the growth factor must be > 1");
}

double OnlineKCenter::distance(const Point& a, std::span<const float> x) const {
  return std::sqrt(squared_distance(a.x.data(), x.data(), dim_));
}

OnlineKCenter::Point* OnlineKCenter::nearest_held(std::span<const float> x, double* d) {
  Point* best = nullptr;
  *d = std::numeric_limits<double>::infinity();
  for (auto* set : {&core_, &extras_})
    for (Point& c : *set) {
      const double dc = distance(c, x);
      if (dc < *d) *d = dc, best = &c;
    }
  return best;
}

// score = distance to the nearest other frame held or in the reserve: how much the
// member adds to the spread of what finish() can choose from.
void OnlineKCenter::rescore_reserve() {
  for (Point& p : reserve_) {
    p.score = std::numeric_limits<double>::infinity();
    for (auto* set : {&core_, &extras_, &reserve_})
      for (const Point& q : *set)
        if (&q != &p) p.score = std::min(p.score, distance(q, p.x));
  }
}

void OnlineKCenter::trim_reserve() {
  const size_t capacity = size_t(k_) - std::min(size_t(k_), extras_.size());
  while (reserve_.size() > capacity) {
    rescore_reserve();
    reserve_.erase(std::min_element(reserve_.begin(), reserve_.end(),
                                    [](const Point& a, const Point& b) { return a.score < b.score; }));
  }
}

void OnlineKCenter::offer_reserve(Point p) {
  const size_t capacity = size_t(k_) - std::min(size_t(k_), extras_.size());
  if (capacity == 0) return;
  if (reserve_.size() < capacity) {
    reserve_.push_back(std::move(p));
    return;
  }
  rescore_reserve();
  auto weakest = std::min_element(reserve_.begin(), reserve_.end(),
                                  [](const Point& a, const Point& b) { return a.score < b.score; });
  // The newcomer's own spread, measured against everything but the member it would replace.
  double spread = std::numeric_limits<double>::infinity();
  for (auto* set : {&core_, &extras_, &reserve_})
    for (const Point& q : *set)
      if (&q != &*weakest) spread = std::min(spread, distance(q, p.x));
  if (spread > weakest->score) *weakest = std::move(p);
}

int64_t OnlineKCenter::add(std::span<const float> x) {
  const int64_t index = seen_;
  if (int64_t(x.size()) != dim_)
    throw Error("online-kcenter: frame " + std::to_string(index) + " has " + std::to_string(x.size()) +
                " values, expected " + std::to_string(dim_));
  ++seen_;
  double d = 0;
  Point* near = nearest_held(x, &d);
  // Absorb: exact duplicates always, otherwise frames within 2r of a held centre.
  if (near && (d == 0 || (r_ > 0 && d < 2 * r_))) {
    near->cover = std::max(near->cover, d);
    if (d > 0) offer_reserve({index, {x.begin(), x.end()}});
  } else {
    core_.push_back({index, {x.begin(), x.end()}});
    while (!extras_.empty() && int64_t(core_.size() + extras_.size()) > k_) release_extra();
    while (int64_t(core_.size()) > k_) merge();
  }
  peak_held_ = std::max(peak_held_, embeddings_held());
  return index;
}

// The extra nearest to the core goes: it loses the least. Its frames move to its nearest
// core centre (within 2r: see the header) and the frame itself is offered to the reserve.
void OnlineKCenter::release_extra() {
  size_t victim = 0, into = 0;
  double victim_d = std::numeric_limits<double>::infinity();
  for (size_t e = 0; e < extras_.size(); ++e)
    for (size_t c = 0; c < core_.size(); ++c) {
      const double dc = distance(core_[c], extras_[e].x);
      if (dc < victim_d) victim_d = dc, victim = e, into = c;
    }
  Point released = std::move(extras_[victim]);
  extras_.erase(extras_.begin() + std::ptrdiff_t(victim));
  core_[into].cover = std::max(core_[into].cover, released.cover + victim_d);
  released.cover = 0;
  offer_reserve(std::move(released));
}

void OnlineKCenter::merge() {
  // k+1 core frames pairwise >= 2r: any two of them 2 * OPT apart at most share an optimal
  // centre, so OPT >= half their closest pair (>= r). Before the first merge r is 0.
  double closest = std::numeric_limits<double>::infinity();
  for (size_t a = 0; a < core_.size(); ++a)
    for (size_t b = a + 1; b < core_.size(); ++b) closest = std::min(closest, distance(core_[a], core_[b].x));
  lower_ = std::max(lower_, closest / 2);
  r_ = (merges_ == 0 ? closest / 2 : r_) * growth_;
  ++merges_;
  // Maximal subset pairwise >= 2r, core first in arrival order (the oldest stay), then the
  // old extras (one far enough joins the core).
  std::vector<Point> candidates = std::move(core_);
  for (Point& e : extras_) candidates.push_back(std::move(e));
  core_.clear();
  extras_.clear();
  std::vector<Point> dropped;
  for (Point& c : candidates) {
    double d = std::numeric_limits<double>::infinity();
    for (const Point& q : core_) d = std::min(d, distance(q, c.x));
    if (d >= 2 * r_) core_.push_back(std::move(c));
    else dropped.push_back(std::move(c));
  }
  // Keep ceil(k/2) held centres: the dropped ones farthest from what is held stay as
  // extras, chosen farthest-first; the others hand their frames to their nearest core
  // centre (within 2r by maximality) and go to the reserve.
  const size_t floor_held = size_t((k_ + 1) / 2);
  while (core_.size() + extras_.size() < floor_held && !dropped.empty()) {
    size_t far = 0;
    double far_d = -1;
    for (size_t i = 0; i < dropped.size(); ++i) {
      double d = 0;
      nearest_held(dropped[i].x, &d);
      if (d > far_d) far_d = d, far = i;
    }
    extras_.push_back(std::move(dropped[far]));
    dropped.erase(dropped.begin() + std::ptrdiff_t(far));
  }
  for (Point& p : dropped) {
    size_t into = 0;
    double d = std::numeric_limits<double>::infinity();
    for (size_t c = 0; c < core_.size(); ++c)
      if (const double dc = distance(core_[c], p.x); dc < d) d = dc, into = c;
    core_[into].cover = std::max(core_[into].cover, p.cover + d);
    p.cover = 0;
  }
  trim_reserve();
  for (Point& p : dropped) offer_reserve(std::move(p));
}

OnlineKCenter::Result OnlineKCenter::finish() const {
  Result r;
  r.core = int64_t(core_.size());
  r.kept = int64_t(core_.size() + extras_.size());
  for (auto* set : {&core_, &extras_})
    for (const Point& c : *set) r.radius_bound = std::max(r.radius_bound, c.cover);
  r.lower_bound = lower_;
  r.worst_case_ratio = 4 * growth_ * growth_ / (growth_ - 1);
  r.merges = merges_;
  r.peak_held = peak_held_;
  std::vector<const Point*> held;
  for (auto* set : {&core_, &extras_})
    for (const Point& c : *set) held.push_back(&c);
  std::vector<int64_t> chosen;
  for (const Point* c : held) chosen.push_back(c->index);
  // Top up farthest-first from the reserve against the held centres.
  std::vector<const Point*> cand;
  for (const Point& p : reserve_) cand.push_back(&p);
  std::vector<double> dist(cand.size(), std::numeric_limits<double>::infinity());
  for (size_t i = 0; i < cand.size(); ++i)
    for (const Point* c : held) dist[i] = std::min(dist[i], distance(*c, cand[i]->x));
  const int64_t want = std::min(k_, seen_);
  while (int64_t(chosen.size()) < want && !cand.empty()) {
    size_t best = 0;
    for (size_t i = 1; i < cand.size(); ++i)
      if (dist[i] > dist[best] || (dist[i] == dist[best] && cand[i]->index < cand[best]->index)) best = i;
    const Point* p = cand[best];
    chosen.push_back(p->index);
    cand.erase(cand.begin() + std::ptrdiff_t(best));
    dist.erase(dist.begin() + std::ptrdiff_t(best));
    for (size_t i = 0; i < cand.size(); ++i) dist[i] = std::min(dist[i], distance(*p, cand[i]->x));
  }
  // Still short (duplicates were absorbed without a reserve entry): any unused frames.
  std::sort(chosen.begin(), chosen.end());
  for (int64_t i = 0; int64_t(chosen.size()) < want; ++i)
    if (!std::binary_search(chosen.begin(), chosen.end(), i))
      chosen.insert(std::lower_bound(chosen.begin(), chosen.end(), i), i);
  r.indices = std::move(chosen);
  return r;
}

}  // namespace vge::select
