#include "profile/trace_events.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

namespace vge::profile {

namespace {

constexpr int kGpuPid = 1, kGpuTid = 1;
constexpr int kHostPid = 2;

nlohmann::json metadata(const char* what, int pid, int tid, const std::string& name) {
  return {{"name", what}, {"ph", "M"}, {"pid", pid}, {"tid", tid}, {"args", {{"name", name}}}};
}

struct Placed {
  const DispatchRecord* r;
  double ts, dur;
};

// GPU events on the host clock (see the header comment for the rules).
std::vector<Placed> place_dispatches(const std::vector<DispatchRecord>& dispatches) {
  std::vector<Placed> out;
  double prev_end = -std::numeric_limits<double>::infinity();
  size_t i = 0;
  while (i < dispatches.size()) {
    size_t j = i;
    double first = std::numeric_limits<double>::infinity();
    for (; j < dispatches.size() && dispatches[j].host_submit_us == dispatches[i].host_submit_us; ++j)
      if (dispatches[j].gpu_us >= 0) first = std::min(first, dispatches[j].gpu_begin_us);
    if (first != std::numeric_limits<double>::infinity()) {
      double offset = dispatches[i].host_submit_us - first;
      offset += std::max(0.0, prev_end - (first + offset));  // no overlap with the previous submission
      for (size_t k = i; k < j; ++k) {
        const DispatchRecord& r = dispatches[k];
        if (r.gpu_us < 0) continue;
        const double ts = std::max(r.gpu_begin_us + offset, prev_end);
        const double end = std::max(r.gpu_end_us + offset, ts);
        out.push_back({&r, ts, end - ts});
        prev_end = end;
      }
    }
    i = j;
  }
  return out;
}

}  // namespace

double host_now_us() {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

nlohmann::json chrome_trace(const std::vector<DispatchRecord>& dispatches, const std::vector<HostSpan>& host,
                            const std::string& device_name) {
  const std::vector<Placed> gpu = place_dispatches(dispatches);
  double base = std::numeric_limits<double>::infinity();
  for (const auto& p : gpu) base = std::min(base, p.ts);
  for (const auto& h : host) base = std::min(base, h.begin_us);
  if (base == std::numeric_limits<double>::infinity()) base = 0;

  nlohmann::json events = nlohmann::json::array();
  events.push_back(metadata("process_name", kGpuPid, kGpuTid, "GPU: " + device_name));
  events.push_back(metadata("thread_name", kGpuPid, kGpuTid, "queue 0: dispatches"));
  events.push_back(metadata("process_name", kHostPid, 1, "host"));
  std::map<std::string, int> tids;  // host track name -> tid, in order of first appearance
  for (const auto& h : host)
    if (!tids.count(h.track)) {
      const int tid = int(tids.size()) + 1;
      tids[h.track] = tid;
      events.push_back(metadata("thread_name", kHostPid, tid, h.track));
    }
  for (const auto& p : gpu) {
    const DispatchRecord& r = *p.r;
    const std::string groups =
        std::to_string(r.groups.x) + "x" + std::to_string(r.groups.y) + "x" + std::to_string(r.groups.z);
    nlohmann::json args{{"shape", r.info.shape}, {"gpu_us", r.gpu_us}, {"flops", r.info.flops},
                        {"bytes", r.info.bytes}, {"workgroups", groups}};
    if (r.gpu_us > 0) {
      args["gflops"] = r.info.flops / r.gpu_us * 1e-3;
      args["gbps"] = r.info.bytes / r.gpu_us * 1e-3;
    }
    events.push_back({{"name", r.info.op}, {"cat", "dispatch"}, {"ph", "X"}, {"ts", p.ts - base},
                      {"dur", p.dur}, {"pid", kGpuPid}, {"tid", kGpuTid}, {"args", args}});
  }
  for (const auto& h : host)
    events.push_back({{"name", h.name}, {"cat", "host"}, {"ph", "X"}, {"ts", h.begin_us - base},
                      {"dur", std::max(0.0, h.end_us - h.begin_us)}, {"pid", kHostPid}, {"tid", tids.at(h.track)}});
  return {{"traceEvents", events}, {"displayTimeUnit", "ms"},
          {"otherData", {{"generator", "vggt-edge profile"}, {"device", device_name}}}};
}

}  // namespace vge::profile
