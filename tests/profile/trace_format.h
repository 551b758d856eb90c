#pragma once
// A checker of Chrome's trace-event format (the "JSON Object Format" of the Trace Event
// Format document, as Perfetto and chrome://tracing read it), for the traces `vggt-edge
// profile --trace` writes:
//   - the root is an object whose "traceEvents" is an array of objects;
//   - every event has a string "name", a one-letter "ph" of the format's phases, integer
//     "pid" and "tid"; "cat" a string and "args" an object when present;
//   - every event but metadata ("M") has a numeric, finite, non-negative "ts" (µs);
//     complete events ("X") a numeric, finite, non-negative "dur";
//   - metadata events are process_name / thread_name / *_sort_index / process_labels, and
//     the name ones carry a string args.name;
//   - per track (pid, tid), complete events appear in non-decreasing ts order and nest
//     properly (an event either ends before the next starts or contains it).
// Returns one line per violation; empty when the trace is well formed.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace vge::test {

std::vector<std::string> trace_format_problems(const nlohmann::json& trace);

// Complete events of one track, in file order.
std::vector<nlohmann::json> track_events(const nlohmann::json& trace, int pid, int tid);

}  // namespace vge::test
