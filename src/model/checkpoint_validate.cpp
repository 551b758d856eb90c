#include "model/checkpoint_validate.h"

#include <algorithm>

#include "quant/quantized_file.h"

namespace vge::model {

size_t CheckpointReport::count(CheckpointIssue::Kind kind) const {
  return size_t(std::count_if(issues.begin(), issues.end(), [&](const auto& i) { return i.kind == kind; }));
}

std::string CheckpointReport::to_string(size_t max_issues) const {
  using K = CheckpointIssue::Kind;
  std::string s = file + ": ";
  if (ok()) return s + "ok, " + std::to_string(matched) + " tensors match (" + std::to_string(skipped) + " skipped)";
  s += std::to_string(issues.size()) + (issues.size() == 1 ? " problem (" : " problems (") +
       std::to_string(count(K::Missing)) + " missing, " + std::to_string(count(K::Unexpected)) + " unexpected, " +
       std::to_string(count(K::WrongShape)) + " mis-shaped, " + std::to_string(count(K::WrongDtype)) +
       " wrong dtype); " + std::to_string(matched) + " tensors match:";
  for (size_t i = 0; i < issues.size() && i < max_issues; ++i) s += "\n  " + issues[i].message;
  if (issues.size() > max_issues) s += "\n  ... and " + std::to_string(issues.size() - max_issues) + " more";
  return s;
}

CheckpointReport validate_checkpoint(const io::SafetensorsFile& file, const CheckpointSpec& spec,
                                     const HeadSet& requested, const ValidateOptions& options) {
  if (!spec.heads.contains(requested))
    throw Error(file.path().string() + ": heads '" + requested.to_string() + "' requested, but the config has only '" +
                spec.heads.to_string() + "'");
  using K = CheckpointIssue::Kind;
  CheckpointReport r;
  r.file = file.path().string();

  for (const std::string& name : file.names()) {
    Part part;
    const bool in_part = part_of(name, part);
    // Skip every tensor of a head the run does not need, whether or not the config has it.
    if (in_part && !part_requested(part, requested)) {
      ++r.skipped;
      continue;
    }
    // A part of a quantised weight (quant/quantized_file.h) stands for the original tensor: checked
    // once, on its data part, by the original shape it records (find_quantized checks the parts).
    bool primary = false;
    if (const auto w = quant::quantized_owner(file, name, &primary)) {
      if (!primary) continue;
      const TensorSpec* want_q = spec.find(*w);
      const auto q = quant::find_quantized(file, *w);
      if (!want_q)
        r.issues.push_back({K::Unexpected, *w, *w + ": unexpected (quantised; not in the VGGT module tree for this config)"});
      else if (q->original != want_q->shape)
        r.issues.push_back({K::WrongShape, *w, *w + ": got " + shape_string(q->original) + " (quantised), expected " +
                                                   shape_string(want_q->shape)});
      else
        ++r.matched;
      continue;
    }
    const TensorSpec* want = spec.find(name);
    const io::TensorInfo& got = file.info(name);
    if (!want) {
      r.issues.push_back({K::Unexpected, name,
                          name + ": unexpected (" + got.dtype_name + " " + shape_string(got.shape) +
                              "; not in the VGGT module tree for this config)"});
      continue;
    }
    bool good = true;
    if (got.shape != want->shape) {
      r.issues.push_back({K::WrongShape, name,
                          name + ": got " + shape_string(got.shape) + ", expected " + shape_string(want->shape)});
      good = false;
    }
    const bool dtype_ok = got.dtype && std::find(options.allowed_dtypes.begin(), options.allowed_dtypes.end(),
                                                 *got.dtype) != options.allowed_dtypes.end();
    if (!dtype_ok) {
      std::string allowed;
      for (DType d : options.allowed_dtypes) allowed += (allowed.empty() ? "" : ", ") + std::string(dtype_name(d));
      r.issues.push_back({K::WrongDtype, name, name + ": dtype " + got.dtype_name + ", expected " + allowed});
      good = false;
    }
    if (good) ++r.matched;
  }
  for (const TensorSpec& t : spec.tensors)
    if (part_requested(t.part, requested) && !file.contains(t.name) && !quant::find_quantized(file, t.name))
      r.issues.push_back({K::Missing, t.name, t.name + ": missing (expected " + shape_string(t.shape) + ")"});
  return r;
}

void require_valid_checkpoint(const io::SafetensorsFile& file, const CheckpointSpec& spec, const HeadSet& requested,
                              const ValidateOptions& options) {
  const CheckpointReport r = validate_checkpoint(file, spec, requested, options);
  if (!r.ok()) throw CheckpointError(r.to_string());
}

}  // namespace vge::model
