#include "profile/trace_format.h"

#include <cmath>
#include <map>
#include <set>

namespace vge::test {

namespace {

bool finite_number(const nlohmann::json& j) { return j.is_number() && std::isfinite(j.get<double>()); }

// Timestamps are doubles in µs: ts + dur of one event and the ts of the next may differ in the
// last bits though they touch. 1 ns is far below any real overlap.
constexpr double kEpsUs = 1e-3;

}  // namespace

std::vector<std::string> trace_format_problems(const nlohmann::json& trace) {
  std::vector<std::string> bad;
  if (!trace.is_object() || !trace.contains("traceEvents") || !trace["traceEvents"].is_array())
    return {"root: expected an object with a \"traceEvents\" array"};
  // Phases of the Trace Event Format document.
  static const std::set<std::string> phases{"B", "E", "X", "i", "I", "C", "b", "n", "e", "s", "t", "f",
                                            "P", "N", "O", "D", "M", "V", "v", "R", "c", "(", ")"};
  static const std::set<std::string> metadata{"process_name", "process_labels", "process_sort_index", "thread_name",
                                              "thread_sort_index"};
  struct Open {
    double end;
  };
  std::map<std::pair<int64_t, int64_t>, std::vector<Open>> stacks;  // per track: enclosing events
  std::map<std::pair<int64_t, int64_t>, double> last_ts;
  size_t i = 0;
  for (const auto& e : trace["traceEvents"]) {
    const std::string at = "event " + std::to_string(i++) + ": ";
    if (!e.is_object()) {
      bad.push_back(at + "not an object");
      continue;
    }
    if (!e.contains("name") || !e["name"].is_string()) bad.push_back(at + "\"name\" must be a string");
    if (!e.contains("ph") || !e["ph"].is_string() || !phases.count(e["ph"].get<std::string>())) {
      bad.push_back(at + "\"ph\" must be one of the format's phases");
      continue;
    }
    if (!e.contains("pid") || !e["pid"].is_number_integer()) bad.push_back(at + "\"pid\" must be an integer");
    if (!e.contains("tid") || !e["tid"].is_number_integer()) bad.push_back(at + "\"tid\" must be an integer");
    if (e.contains("cat") && !e["cat"].is_string()) bad.push_back(at + "\"cat\" must be a string");
    if (e.contains("args") && !e["args"].is_object()) bad.push_back(at + "\"args\" must be an object");
    const std::string ph = e["ph"];
    if (ph == "M") {
      const std::string name = e.value("name", "");
      if (!metadata.count(name)) bad.push_back(at + "unknown metadata event \"" + name + "\"");
      if ((name == "process_name" || name == "thread_name") &&
          !(e.contains("args") && e["args"].is_object() && e["args"].contains("name") && e["args"]["name"].is_string()))
        bad.push_back(at + name + " needs a string args.name");
      continue;
    }
    if (!e.contains("ts") || !finite_number(e["ts"]) || e["ts"].get<double>() < 0) {
      bad.push_back(at + "\"ts\" must be a finite number >= 0");
      continue;
    }
    if (ph != "X") continue;
    if (!e.contains("dur") || !finite_number(e["dur"]) || e["dur"].get<double>() < 0) {
      bad.push_back(at + "complete event needs a finite \"dur\" >= 0");
      continue;
    }
    if (!e["pid"].is_number_integer() || !e["tid"].is_number_integer()) continue;
    const std::pair<int64_t, int64_t> track{e["pid"].get<int64_t>(), e["tid"].get<int64_t>()};
    const double ts = e["ts"].get<double>(), end = ts + e["dur"].get<double>();
    if (last_ts.count(track) && ts < last_ts[track] - kEpsUs) bad.push_back(at + "ts goes backwards on its track");
    last_ts[track] = ts;
    auto& stack = stacks[track];
    while (!stack.empty() && stack.back().end <= ts + kEpsUs) stack.pop_back();
    if (!stack.empty() && end > stack.back().end + kEpsUs) bad.push_back(at + "overlaps an earlier event of its track without nesting");
    stack.push_back({end});
  }
  return bad;
}

std::vector<nlohmann::json> track_events(const nlohmann::json& trace, int pid, int tid) {
  std::vector<nlohmann::json> out;
  for (const auto& e : trace.at("traceEvents"))
    if (e.value("ph", "") == "X" && e.value("pid", -1) == pid && e.value("tid", -1) == tid) out.push_back(e);
  return out;
}

}  // namespace vge::test
