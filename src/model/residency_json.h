#pragma once
// model::ResidencyDecision as JSON (`bench model --json`, report.json, profile workloads).
#include <nlohmann/json.hpp>
#include <string>

#include "model/residency.h"

namespace vge::model {

inline nlohmann::json residency_json(const std::string& requested, const ResidencyDecision& d) {
  nlohmann::json j{{"requested", requested}, {"streamed", d.stream}, {"reason", d.reason}};
  if (requested == "auto") {
    j["measured"] = d.measured;
    j["weight_bytes"] = d.weight_bytes;
    j["activation_peak_bytes"] = d.activation_peak;
    j["in_use_bytes"] = d.in_use;
    j["margin_bytes"] = d.margin;
    j["needed_bytes"] = d.needed();
    j["budget_bytes"] = d.budget;
    j["decision_seconds"] = d.seconds;
  }
  return j;
}

}  // namespace vge::model
