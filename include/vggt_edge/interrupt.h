#pragma once
// Public: stopping a long run cleanly. A stop request (the CLI's SIGINT/SIGTERM handler,
// or an application embedding the engine) is a flag; long loops call throw_if_stopped()
// at their safe points (between aggregator blocks and heads, embedding batches, tensors
// of a quantisation, sweep runs), which throws vge::Interrupted. Unwinding then runs the
// destructors that remove this run's partial outputs (io::AtomicFile's temp file,
// io::StagedOutputDir's staging folder), so nothing half-written stays behind.
//
// Interrupted is deliberately not a vge::Error: code that recovers from errors (a CPU
// fallback when a device fails) must not swallow a stop.
#include <atomic>
#include <exception>
#include <string>

namespace vge {

class Interrupted : public std::exception {
 public:
  Interrupted(int signal, std::string where) : signal_(signal), where_(std::move(where)) {
    what_ = "interrupted" + (where_.empty() ? std::string() : " during " + where_);
  }
  int signal() const { return signal_; }  // the signal number, or 0 for a request from code
  const std::string& where() const { return where_; }
  const char* what() const noexcept override { return what_.c_str(); }

 private:
  int signal_;
  std::string where_, what_;
};

namespace detail {
// 0: running; -1: stop requested by code; a signal number: stop requested by that signal.
// Lock-free, so a signal handler may store to it.
inline std::atomic<int> g_stop_request{0};
static_assert(std::atomic<int>::is_always_lock_free);
}  // namespace detail

// Async-signal-safe: only an atomic store.
inline void request_stop(int signal = -1) noexcept { detail::g_stop_request.store(signal == 0 ? -1 : signal); }
inline bool stop_requested() noexcept { return detail::g_stop_request.load(std::memory_order_relaxed) != 0; }
inline void clear_stop_request() noexcept { detail::g_stop_request.store(0); }  // tests; an app reusing the engine

// A safe point: throws Interrupted (naming `where`, e.g. "aggregator 5/24") once a stop was requested.
inline void throw_if_stopped(const std::string& where = "") {
  const int s = detail::g_stop_request.load(std::memory_order_relaxed);
  if (s != 0) throw Interrupted(s > 0 ? s : 0, where);
}

}  // namespace vge
