#pragma once
// Checks a safetensors checkpoint against the spec a config implies, and reports
// every problem at once (not only the first): missing, unexpected, mis-shaped and
// wrongly typed tensors, e.g.
//   aggregator.frame_blocks.3.attn.qkv.weight: got [3072, 512], expected [3072, 1024]
// The aggregator is always checked; a head is checked only when requested, so a
// checkpoint may omit the heads a run does not use (their tensors, present or not,
// are skipped).
#include <cstddef>
#include <string>
#include <vector>

#include "io/safetensors.h"
#include "model/checkpoint_spec.h"

namespace vge::model {

// The checkpoint does not fit the config; the message is CheckpointReport::to_string().
class CheckpointError : public Error {
 public:
  using Error::Error;
};

struct CheckpointIssue {
  enum class Kind : uint8_t { Missing, Unexpected, WrongShape, WrongDtype };
  Kind kind;
  std::string tensor;
  std::string message;  // starts with the tensor name
};

struct CheckpointReport {
  std::string file;
  std::vector<CheckpointIssue> issues;  // checkpoint-file order, then the missing ones in spec order
  size_t matched = 0;  // tensors checked and right
  size_t skipped = 0;  // tensors of heads not requested (not checked)

  bool ok() const { return issues.empty(); }
  size_t count(CheckpointIssue::Kind kind) const;
  // "<file>: 3 problems (1 missing, 1 unexpected, 1 mis-shaped, 0 wrong dtype); 530 tensors match:" and
  // one line per issue, at most `max_issues` of them.
  std::string to_string(size_t max_issues = 40) const;
};

struct ValidateOptions {
  // Element types accepted for weights (the quantization issue may add I8).
  std::vector<DType> allowed_dtypes = {DType::F32, DType::F16, DType::BF16};
};

// Throws vge::Error when `requested` names a head the spec's config disables.
CheckpointReport validate_checkpoint(const io::SafetensorsFile& file, const CheckpointSpec& spec,
                                     const HeadSet& requested, const ValidateOptions& options = {});

// validate_checkpoint, throwing CheckpointError with the report unless it is ok.
void require_valid_checkpoint(const io::SafetensorsFile& file, const CheckpointSpec& spec, const HeadSet& requested,
                              const ValidateOptions& options = {});

}  // namespace vge::model
