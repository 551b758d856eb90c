#include "select/sequence_path.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vggt_edge/error.h"

namespace vge::select {

std::vector<double> path_coordinates(const Embeddings& e) {
  std::vector<double> s(size_t(e.n), 0.0);
  if (e.n < 2) return s;
  std::vector<double> step(size_t(e.n - 1));
  double sum = 0;
  for (int64_t t = 0; t + 1 < e.n; ++t)
    sum += step[size_t(t)] = std::sqrt(squared_distance(e.row_ptr(t), e.row_ptr(t + 1), e.dim));
  const double floor = path_floor(sum / double(step.size()));
  for (size_t t = 0; t < step.size(); ++t) s[t + 1] = s[t] + step[t] + floor;
  return s;
}

double path_floor(double mean_step) {
  // All frames identical (a still video): time alone orders them.
  return mean_step > 0 ? kPathFloor * mean_step : 1.0;
}

double PathWalker::add(std::span<const float> x) {
  if (!previous_.empty()) {
    if (x.size() != previous_.size()) throw Error("path: frames of different embedding sizes");
    walked_ += std::sqrt(squared_distance(x.data(), previous_.data(), int64_t(x.size())));
  }
  previous_.assign(x.begin(), x.end());
  return walked_;
}

namespace {

// The fewest centres covering every s within r: each centre is the last frame within r
// of the first frame not yet covered. Returns them ascending.
std::vector<int64_t> greedy_cover(std::span<const double> s, double r) {
  std::vector<int64_t> centres;
  const auto begin = s.begin();
  auto first_uncovered = begin;
  while (first_uncovered != s.end()) {
    const auto centre = std::upper_bound(first_uncovered, s.end(), *first_uncovered + r) - 1;
    centres.push_back(int64_t(centre - begin));
    first_uncovered = std::upper_bound(centre, s.end(), *centre + r);
  }
  return centres;
}

// For each frame, the index (into `centres`, ascending frames) of its nearest centre.
std::vector<size_t> nearest_centre(std::span<const double> s, const std::vector<int64_t>& centres) {
  std::vector<size_t> a(s.size());
  size_t c = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    while (c + 1 < centres.size() && std::abs(s[size_t(centres[c + 1])] - s[i]) <= std::abs(s[i] - s[size_t(centres[c])]))
      ++c;
    a[i] = c;
  }
  return a;
}

}  // namespace

void path_coverage(std::span<const double> s, std::span<const int64_t> chosen, double* radius, double* mean) {
  if (chosen.empty()) throw Error("path coverage of an empty selection");
  std::vector<int64_t> c(chosen.begin(), chosen.end());
  std::sort(c.begin(), c.end());
  double worst = 0, sum = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    // The nearest chosen frame in s is next to i's position among the chosen ones.
    const auto it = std::lower_bound(c.begin(), c.end(), int64_t(i));
    double d = std::numeric_limits<double>::infinity();
    if (it != c.end()) d = std::abs(s[size_t(*it)] - s[i]);
    if (it != c.begin()) d = std::min(d, std::abs(s[i] - s[size_t(*(it - 1))]));
    worst = std::max(worst, d);
    sum += d;
  }
  if (radius) *radius = worst;
  if (mean) *mean = s.empty() ? 0 : sum / double(s.size());
}

PathKCenterResult kcenter_on_path(std::span<const double> s, int64_t k) {
  const int64_t n = int64_t(s.size());
  if (k < 1 || k > n) throw Error("kcenter: k = " + std::to_string(k) + " must be in [1, " + std::to_string(n) + "]");
  for (size_t i = 1; i < s.size(); ++i)
    if (!(s[i] >= s[i - 1])) throw Error("kcenter on the path: coordinates must be non-decreasing");
  // Bisection on r: greedy_cover's count is non-increasing in r, and r = s_{n-1} - s_0
  // needs one centre. 100 halvings reach double resolution of any path length.
  double lo = 0, hi = s.back() - s.front();
  if (int64_t(greedy_cover(s, 0).size()) <= k) hi = 0;
  for (int it = 0; it < 100 && hi - lo > 0; ++it) {
    const double mid = lo + (hi - lo) / 2;
    if (mid <= lo || mid >= hi) break;
    (int64_t(greedy_cover(s, mid).size()) <= k ? hi : lo) = mid;
  }
  std::vector<int64_t> centres = greedy_cover(s, hi);
  double radius = 0;
  path_coverage(s, centres, &radius, nullptr);
  // Each centre to its cluster's median frame where the cluster stays within the radius:
  // the same optimal radius, a smaller mean. Clusters are runs of frames, so it stays sorted.
  for (int pass = 0; pass < 8; ++pass) {
    const auto owner = nearest_centre(s, centres);
    bool moved = false;
    size_t lo_i = 0;
    for (size_t c = 0; c < centres.size(); ++c) {
      size_t hi_i = lo_i;
      while (hi_i + 1 < owner.size() && owner[hi_i + 1] == c) ++hi_i;
      if (owner[lo_i] == c) {
        const size_t median = lo_i + (hi_i - lo_i) / 2;
        if (int64_t(median) != centres[c] && s[median] - s[lo_i] <= radius && s[hi_i] - s[median] <= radius) {
          centres[c] = int64_t(median);
          moved = true;
        }
        lo_i = hi_i + 1;
      }
    }
    if (!moved) break;
  }
  // Fewer than k centres already reach the optimum (duplicates, k close to n): the rest
  // farthest-first, which never raises the radius and lowers the mean.
  std::sort(centres.begin(), centres.end());
  centres.erase(std::unique(centres.begin(), centres.end()), centres.end());
  while (int64_t(centres.size()) < k) {
    int64_t best = -1;
    double best_d = -1;
    for (int64_t i = 0; i < n; ++i) {
      if (std::binary_search(centres.begin(), centres.end(), i)) continue;
      const auto it = std::lower_bound(centres.begin(), centres.end(), i);
      double d = std::numeric_limits<double>::infinity();
      if (it != centres.end()) d = s[size_t(*it)] - s[size_t(i)];
      if (it != centres.begin()) d = std::min(d, s[size_t(i)] - s[size_t(*(it - 1))]);
      if (d > best_d) best_d = d, best = i;
    }
    centres.insert(std::lower_bound(centres.begin(), centres.end(), best), best);
  }
  PathKCenterResult r;
  r.indices = std::move(centres);
  path_coverage(s, r.indices, &r.radius, &r.mean);
  r.path_length = s.empty() ? 0 : s.back() - s.front();
  return r;
}

OnlinePathKCenter::OnlinePathKCenter(int64_t k) : k_(k), capacity_(std::max<int64_t>(3, kSketchPerCentre * k)) {
  if (k < 1) throw Error("online-kcenter: k = " + std::to_string(k) + " must be >= 1");
}

double OnlinePathKCenter::floor_now() const {
  const Mark& last = sketch_.back();
  return path_floor(last.index > 0 ? last.walked / double(last.index) : 0.0);
}

void OnlinePathKCenter::add(double walked) {
  if (!sketch_.empty() && !(walked >= sketch_.back().walked))
    throw Error("online-kcenter on the path: walked distances must be non-decreasing");
  sketch_.push_back({seen_++, walked});
  if (int64_t(sketch_.size()) <= capacity_) return;
  // Drop the interior frame whose neighbours are closest: the gap it leaves is the
  // shortest possible, so the sketch stays as even as its frames allow.
  const double f = floor_now();
  auto gap = [&](size_t i) { return s_of(sketch_[i + 1], f) - s_of(sketch_[i - 1], f); };
  size_t drop = 1;
  for (size_t i = 2; i + 1 < sketch_.size(); ++i)
    if (gap(i) < gap(drop)) drop = i;
  sketch_.erase(sketch_.begin() + std::ptrdiff_t(drop));
}

std::vector<int64_t> OnlinePathKCenter::finish() const {
  const int64_t want = std::min(k_, seen_);
  if (want == 0) return {};
  std::vector<double> pos;  // s of the held frames, with the final floor
  const double f = floor_now();
  for (const Mark& m : sketch_) pos.push_back(s_of(m, f));
  if (int64_t(sketch_.size()) == seen_) return kcenter_on_path(pos, want).indices;  // nothing dropped: offline, exactly
  // Cover of [s_first, s_last] by held frames, where a gap that hides dropped frames counts
  // as filled (they may lie anywhere in it):
  // from the first uncovered point x, the centre is the last held frame within r of x, and
  // it covers up to its s + r. Infeasible (a huge count) when no held frame is within r of x.
  const auto infeasible = std::numeric_limits<int64_t>::max();
  auto cover = [&](double r, std::vector<int64_t>* centres) {
    int64_t count = 0;
    double x = pos.front();
    size_t j = 0, previous = std::numeric_limits<size_t>::max();
    while (true) {
      while (j + 1 < sketch_.size() && pos[j + 1] <= x + r) ++j;
      // No held frame within r of x, or none past the previous centre: a gap wider than 2r.
      if (pos[j] < x - r || j == previous) return infeasible;
      previous = j;
      ++count;
      if (centres) centres->push_back(int64_t(j));
      const double reach = pos[j] + r;
      if (reach >= pos.back()) return count;
      // The first held frame past the reach; the gap before it may hide frames just past
      // the reach (continuous), or none (the next frame is that one).
      size_t m = j;
      while (pos[m] <= reach) ++m;
      x = sketch_[m].index - sketch_[m - 1].index > 1 ? reach : pos[m];
    }
  };
  double lo = 0, hi = pos.back() - pos.front();
  for (int it = 0; it < 100 && hi > lo; ++it) {
    const double mid = lo + (hi - lo) / 2;
    if (mid <= lo || mid >= hi) break;
    (cover(mid, nullptr) <= want ? hi : lo) = mid;
  }
  std::vector<int64_t> at;
  cover(hi, &at);
  std::vector<int64_t> chosen;
  for (int64_t i : at) chosen.push_back(sketch_[size_t(i)].index);
  std::sort(chosen.begin(), chosen.end());
  chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
  // Fewer than k reach the radius: add held frames farthest from the chosen ones.
  while (int64_t(chosen.size()) < want) {
    int64_t best = -1;
    double best_d = -1;
    for (size_t a = 0; a < sketch_.size(); ++a) {
      if (std::binary_search(chosen.begin(), chosen.end(), sketch_[a].index)) continue;
      double d = std::numeric_limits<double>::infinity();
      for (size_t c = 0; c < sketch_.size(); ++c)
        if (std::binary_search(chosen.begin(), chosen.end(), sketch_[c].index)) d = std::min(d, std::abs(pos[c] - pos[a]));
      if (d > best_d) best_d = d, best = sketch_[a].index;
    }
    if (best < 0) break;  // the sketch is exhausted (only when k exceeds it: never, capacity >= k)
    chosen.insert(std::lower_bound(chosen.begin(), chosen.end(), best), best);
  }
  return chosen;
}

}  // namespace vge::select
