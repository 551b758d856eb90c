#pragma once
// The human-readable output of `vggt-edge profile`: the roof, the op table and comparisons.
#include <cstdio>

#include "profile/compare.h"
#include "profile/profile_data.h"

namespace vge::profile {

void print_roof(std::FILE* out, const Roof& roof);
// Header (what ran, GPU and host time per run, the timing check) and the `top` heaviest
// (op, shape) rows, then the per-op roll-up.
void print_profile(std::FILE* out, const Profile& p, size_t top);
void print_comparison(std::FILE* out, const Comparison& c, const std::string& baseline_name, size_t top);

}  // namespace vge::profile
