#include "model/heads/head_act.h"

#include <cmath>

#include "vggt_edge/error.h"

namespace vge::model {

float apply_activation(float x, const std::string& act) {
  if (act == "linear") return x;
  if (act == "relu") return x > 0.f ? x : 0.f;
  if (act == "exp") return std::exp(x);
  if (act == "expp1") return 1.f + std::exp(x);
  if (act == "inv_log") return (x > 0.f ? 1.f : (x < 0.f ? -1.f : 0.f)) * std::expm1(std::fabs(x));
  throw Error("unknown activation '" + act + "'");
}

void activate_pose(std::span<float> p, const std::string& trans_act, const std::string& quat_act,
                   const std::string& fl_act) {
  if (p.size() % 9) throw Error("activate_pose: pose encodings have 9 values");
  for (size_t i = 0; i < p.size(); ++i) {
    const size_t k = i % 9;
    p[i] = apply_activation(p[i], k < 3 ? trans_act : (k < 7 ? quat_act : fl_act));
  }
}

}  // namespace vge::model
