#pragma once
// An environment variable set for one scope (tests that choose kernels or paths by environment).
#include <cstdlib>
#include <string>

namespace vge::test {

// Sets (or with nullptr unsets) an environment variable for one scope, restoring it afterwards:
// a test that picks a kernel by environment must not pick it for the tests after it when a
// binary runs many tests in one process.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old, had_ = true;
    value ? setenv(name, value, 1) : unsetenv(name);
  }
  ~ScopedEnv() { had_ ? setenv(name_, old_.c_str(), 1) : unsetenv(name_); }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::string old_;
  bool had_ = false;
};

}  // namespace vge::test
