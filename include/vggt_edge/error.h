#pragma once
// Public: every error vggt-edge reports to a user derives from vge::Error; its
// message names the file, tensor or device and the problem.
#include <stdexcept>

namespace vge {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The command line itself is wrong (a bad option value, options that do not go together,
// a missing one): the program exits 2, as for the parser's own errors, instead of 1.
class UsageError : public Error {
 public:
  using Error::Error;
};

}  // namespace vge
