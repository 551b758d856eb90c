#pragma once
// Public: every error vggt-edge reports to a user derives from vge::Error; its
// message names the file, tensor or device and the problem.
#include <stdexcept>

namespace vge {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace vge
