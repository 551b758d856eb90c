#include "profile/op_stats.h"

#include <algorithm>
#include <map>

namespace vge::profile {

double median_of(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

namespace {

struct Accumulator {
  std::vector<double> us;
  double gap = 0, flops = 0, bytes = 0;
};

// Calls fn(first, last) for each submission: a run of records sharing host_submit_us.
template <class Fn>
void for_each_submission(const std::vector<DispatchRecord>& records, Fn&& fn) {
  size_t i = 0;
  while (i < records.size()) {
    size_t j = i;
    while (j < records.size() && records[j].host_submit_us == records[i].host_submit_us) ++j;
    fn(i, j);
    i = j;
  }
}

std::vector<OpStats> aggregate(const std::vector<DispatchRecord>& records, bool by_shape) {
  std::map<std::pair<std::string, std::string>, Accumulator> groups;
  const std::vector<double> gaps = launch_gaps(records);
  double all_us = 0;
  for (size_t i = 0; i < records.size(); ++i) {
    const auto& r = records[i];
    if (r.gpu_us < 0) continue;
    auto& a = groups[{r.info.op, by_shape ? r.info.shape : std::string()}];
    a.us.push_back(r.gpu_us);
    a.gap += gaps[i];
    a.flops += r.info.flops;
    a.bytes += r.info.bytes;
    all_us += r.gpu_us;
  }
  std::vector<OpStats> out;
  for (auto& [key, a] : groups) {
    OpStats s;
    s.op = key.first;
    s.shape = key.second;
    s.count = int64_t(a.us.size());
    for (double u : a.us) s.total_us += u;
    s.median_us = median_of(a.us);
    s.min_us = *std::min_element(a.us.begin(), a.us.end());
    s.max_us = *std::max_element(a.us.begin(), a.us.end());
    s.share = all_us > 0 ? s.total_us / all_us : 0;
    s.gap_us = a.gap;
    s.flops = a.flops / double(s.count);
    s.bytes = a.bytes / double(s.count);
    out.push_back(std::move(s));
  }
  // Largest first; ties by name so the order is deterministic.
  std::sort(out.begin(), out.end(), [](const OpStats& a, const OpStats& b) {
    if (a.total_us != b.total_us) return a.total_us > b.total_us;
    return std::tie(a.op, a.shape) < std::tie(b.op, b.shape);
  });
  return out;
}

}  // namespace

std::vector<OpStats> aggregate_by_op_shape(const std::vector<DispatchRecord>& records) { return aggregate(records, true); }
std::vector<OpStats> aggregate_by_op(const std::vector<DispatchRecord>& records) { return aggregate(records, false); }

std::vector<double> launch_gaps(const std::vector<DispatchRecord>& records) {
  std::vector<double> gaps(records.size(), 0.0);
  for_each_submission(records, [&](size_t first, size_t last) {
    bool any = false;
    double end = 0;
    for (size_t k = first; k < last; ++k) {
      const auto& r = records[k];
      if (r.gpu_us < 0) continue;
      if (any) gaps[k] = std::max(0.0, r.gpu_begin_us - end);
      end = any ? std::max(end, r.gpu_end_us) : r.gpu_end_us;
      any = true;
    }
  });
  return gaps;
}

TimingCheck check_timing(const std::vector<DispatchRecord>& records) {
  TimingCheck t;
  const std::vector<double> gaps = launch_gaps(records);
  for_each_submission(records, [&](size_t first, size_t last) {
    bool any = false;
    double begin = 0, end = 0;
    for (size_t k = first; k < last; ++k) {
      const auto& r = records[k];
      if (r.gpu_us < 0) continue;
      begin = any ? std::min(begin, r.gpu_begin_us) : r.gpu_begin_us;
      end = any ? std::max(end, r.gpu_end_us) : r.gpu_end_us;
      any = true;
      t.dispatch_sum_us += r.gpu_us;
      t.gap_sum_us += gaps[k];
      ++t.dispatches;
    }
    if (any) {
      ++t.submissions;
      t.span_sum_us += end - begin;
    }
  });
  return t;
}

}  // namespace vge::profile
