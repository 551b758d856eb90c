#include "quant/auto_scheme.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "io/atomic_file.h"
#include "runtime/dtype.h"

namespace vge::quant {

double MeasuredError::score() const {
  double s = 0;
  for (const OutputError* e : {&depth, &world_points, &pose_enc}) s += std::max(0.0, 1.0 - e->corr);
  return s;
}

std::filesystem::path sensitivity_path(const std::filesystem::path& checkpoint) {
  return checkpoint.string() + ".sensitivity.json";
}

namespace {

constexpr const char* kTableFormat = "vggt-edge-sensitivity-1";

nlohmann::ordered_json to_json(const OutputError& e) { return {{"corr", e.corr}, {"rel_rmse", e.rel_rmse}}; }

OutputError output_from(const nlohmann::json& j) { return {j.at("corr").get<double>(), j.at("rel_rmse").get<double>()}; }

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

}  // namespace

void write_sensitivity(const SensitivityTable& t, const std::filesystem::path& path, bool overwrite) {
  nlohmann::ordered_json groups = nlohmann::ordered_json::array();
  for (const auto& g : t.groups) {
    nlohmann::ordered_json m = nlohmann::ordered_json::object();
    for (const auto& [scheme, e] : g.measured)
      m[scheme_name(scheme)] = {{"score", e.score()},
                                {"depth", to_json(e.depth)},
                                {"world_points", to_json(e.world_points)},
                                {"pose_enc", to_json(e.pose_enc)}};
    nlohmann::ordered_json gj{{"group", g.name}, {"tensors", g.tensors}, {"measured", m}};
    if (!g.calibration.empty()) gj["calibration"] = g.calibration;
    groups.push_back(std::move(gj));
  }
  const nlohmann::ordered_json j{{"format", kTableFormat},
                                 {"checkpoint", t.checkpoint},
                                 {"checkpoint_bytes", t.checkpoint_bytes},
                                 {"calibration", t.calibration},
                                 {"int4_group", t.group},
                                 {"int8g_group", t.group8},
                                 {"int8_mean", t.int8_mean},
                                 {"int4_offset", t.int4_offset},
                                 {"seconds", t.seconds},
                                 {"score", "sum over depth, world_points, pose_enc of max(0, 1 - corr) against fp32, "
                                           "with only this group in this precision"},
                                 {"groups", groups}};
  io::write_file_atomic(path, j.dump(1) + "\n", overwrite);
}

SensitivityTable read_sensitivity(const std::filesystem::path& path, const std::filesystem::path& checkpoint) {
  std::ifstream in(path);
  if (!in)
    throw Error(path.string() + ": no sensitivity table (make it with `vggt-edge quantize --measure-sensitivity "
                "--weights " + checkpoint.string() + "`)");
  SensitivityTable t;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.at("format").get<std::string>() != kTableFormat) throw Error("format is not " + std::string(kTableFormat));
    t.checkpoint = j.at("checkpoint").get<std::string>();
    t.checkpoint_bytes = j.at("checkpoint_bytes").get<uint64_t>();
    t.calibration = j.at("calibration").get<std::string>();
    t.group = j.at("int4_group").get<int64_t>();
    t.group8 = j.at("int8g_group").get<int64_t>();
    t.int8_mean = j.at("int8_mean").get<bool>();
    t.int4_offset = j.at("int4_offset").get<bool>();
    t.seconds = j.at("seconds").get<double>();
    for (const auto& g : j.at("groups")) {
      SensitivityGroup sg;
      sg.name = g.at("group").get<std::string>();
      sg.tensors = g.at("tensors").get<std::vector<std::string>>();
      sg.calibration = g.value("calibration", std::string());
      for (const auto& [k, v] : g.at("measured").items()) {
        Scheme s;
        if (!parse_scheme(k, s)) throw Error("group " + sg.name + ": unknown precision '" + k + "'");
        sg.measured[s] = {output_from(v.at("depth")), output_from(v.at("world_points")), output_from(v.at("pose_enc"))};
      }
      t.groups.push_back(std::move(sg));
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(path.string() + ": not a sensitivity table: " + e.what());
  } catch (const Error& e) {
    throw Error(path.string() + ": " + e.what());
  }
  std::error_code ec;
  const uint64_t size = std::filesystem::file_size(checkpoint, ec);
  if (t.checkpoint != checkpoint.filename().string() || (!ec && size != t.checkpoint_bytes))
    throw Error(path.string() + ": measured on " + t.checkpoint + " (" + std::to_string(t.checkpoint_bytes) +
                " bytes), not on " + checkpoint.string() + " (" + std::to_string(size) +
                " bytes): measure again with --measure-sensitivity");
  return t;
}

std::string sensitivity_group(const std::string& name, int64_t blocks_per_group) {
  std::vector<std::string> parts;
  for (size_t p = 0; p <= name.size();) {
    const size_t e = std::min(name.find('.', p), name.size());
    parts.push_back(name.substr(p, e - p));
    p = e + 1;
  }
  std::string prefix;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    if (all_digits(parts[i])) {
      const int64_t n = std::stoll(parts[i]), b = std::max<int64_t>(1, blocks_per_group);
      const int64_t lo = n / b * b;
      return prefix + (b == 1 ? std::to_string(n) : std::to_string(lo) + "-" + std::to_string(lo + b - 1));
    }
    prefix += parts[i] + ".";
  }
  // No index: its module, at most three components deep ("depth_head.scratch.refinenet1": a
  // fusion block with its convs, measured together).
  std::string module;
  for (size_t i = 0; i + 1 < parts.size() && i < 3; ++i) module += (i ? "." : "") + parts[i];
  return module.empty() ? name : module;
}

std::vector<SensitivityGroup> sensitivity_groups(const std::vector<io::TensorDecl>& source, const QuantizeOptions& o,
                                                 int64_t blocks_per_group) {
  std::vector<SensitivityGroup> groups;
  std::map<std::string, size_t> index;
  for (const auto& t : source) {
    if (!quantizes(t.name, t.shape, o)) continue;
    const std::string g = sensitivity_group(t.name, blocks_per_group);
    auto [it, added] = index.emplace(g, groups.size());
    if (added) groups.push_back({g, {}, {}});
    groups[it->second].tensors.push_back(t.name);
  }
  return groups;
}

uint64_t stored_bytes(const Shape& original, const std::string& name, Scheme p, const QuantizeOptions& o) {
  const Shape g = gemm_shape(original, layout_for(name, original));
  const uint64_t N = uint64_t(g[0]), K = uint64_t(g[1]);
  switch (p) {
    case Scheme::Int8: return N * K + 4 * N * (o.int8_mean ? 2 : 1);
    case Scheme::Int8Group: return N * K + 4 * N * ((K + o.group8 - 1) / o.group8);
    case Scheme::Int4: return N * ((K + 1) / 2) + 4 * N * ((K + o.group - 1) / o.group);
    case Scheme::F16: return 2 * N * K;
  }
  return 4 * N * K;
}

namespace {

std::string score_text(double s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", s);
  return b;
}

}  // namespace

AutoPlan choose_auto_plan(const SensitivityTable& t, const std::vector<io::TensorDecl>& source,
                          const QuantizeOptions& o, uint64_t budget_bytes) {
  std::map<std::string, const io::TensorDecl*> decl;
  uint64_t fixed = 0;  // tensors stored as they are
  for (const auto& d : source) {
    if (quantizes(d.name, d.shape, o)) decl[d.name] = &d;
    else fixed += uint64_t(numel(d.shape)) * dtype_size(d.dtype);
  }
  // Each group's options: (precision, bytes, score); fp16 scored 0 unless measured.
  struct Option {
    Scheme scheme;
    uint64_t bytes;
    double score;
  };
  struct Group {
    const SensitivityGroup* g;
    std::vector<Option> options;
    size_t chosen = 0;
    int step = 0;  // the greedy step that last upgraded it (0: started there)
  };
  // Each output's errors in units of its total with int8 everywhere (Σ over groups): the targets
  // are per output, and a plain sum would spend the budget on the outputs with the largest errors
  // while one with small ones (pose_enc, ~3× smaller here) stays the worst against its target.
  double unit[3] = {0, 0, 0};
  for (const auto& sg : t.groups) {
    auto it = sg.measured.find(Scheme::Int8);
    if (it == sg.measured.end()) it = sg.measured.find(Scheme::Int8Group);
    if (it == sg.measured.end()) continue;
    const MeasuredError& e = it->second;
    unit[0] += std::max(0.0, 1 - e.depth.corr), unit[1] += std::max(0.0, 1 - e.world_points.corr);
    unit[2] += std::max(0.0, 1 - e.pose_enc.corr);
  }
  auto normalised = [&](const MeasuredError& e) {
    const double d[3] = {1 - e.depth.corr, 1 - e.world_points.corr, 1 - e.pose_enc.corr};
    double s = 0;
    for (int i = 0; i < 3; ++i) s += std::max(0.0, d[i]) / (unit[i] > 0 ? unit[i] : 1.0);
    return s;
  };
  std::vector<Group> groups;
  std::set<std::string> covered;
  for (const auto& sg : t.groups) {
    Group gr{&sg, {}, 0, 0};
    std::map<Scheme, double> scores;
    for (const auto& [s, e] : sg.measured) scores[s] = normalised(e);
    if (scores.empty()) scores[o.scheme] = 0.0;  // not measured (the track head): the scheme's default
    else if (!scores.count(Scheme::F16)) scores[Scheme::F16] = 0.0;
    for (const auto& [s, score] : scores) {
      uint64_t bytes = 0;
      for (const auto& name : sg.tensors) {
        auto it = decl.find(name);
        if (it == decl.end()) throw Error("sensitivity table: " + name + " (group " + sg.name + ") is not a quantisable weight of the checkpoint");
        bytes += stored_bytes(it->second->shape, name, s, o);
      }
      gr.options.push_back({s, bytes, score});
    }
    for (const auto& name : sg.tensors) covered.insert(name);
    gr.chosen = size_t(std::min_element(gr.options.begin(), gr.options.end(),
                                        [](const Option& a, const Option& b) { return a.bytes < b.bytes; }) -
                       gr.options.begin());
    groups.push_back(std::move(gr));
  }
  for (const auto& [name, d] : decl)
    if (!covered.count(name)) throw Error("sensitivity table: " + name + " is in no measured group: measure again");
  uint64_t total = fixed;
  for (const auto& g : groups) total += g.options[g.chosen].bytes;
  if (total > budget_bytes)
    throw Error("--budget-gb " + score_text(double(budget_bytes) / 1e9) + ": the smallest precisions measured take " +
                score_text(double(total) / 1e9) + " GB");
  for (int step = 1;; ++step) {
    double best_gain = 0;
    Group* best = nullptr;
    size_t best_option = 0;
    for (auto& g : groups) {
      const Option& cur = g.options[g.chosen];
      for (size_t i = 0; i < g.options.size(); ++i) {
        const Option& c = g.options[i];
        if (c.score >= cur.score || total - cur.bytes + c.bytes > budget_bytes) continue;
        // Per added byte; an option that is smaller too is free (a gain per byte of 1/1).
        const double gain = (cur.score - c.score) / double(c.bytes > cur.bytes ? c.bytes - cur.bytes : 1);
        if (gain > best_gain) {
          best_gain = gain;
          best = &g;
          best_option = i;
        }
      }
    }
    if (!best) break;
    total = total - best->options[best->chosen].bytes + best->options[best_option].bytes;
    best->chosen = best_option;
    best->step = step;
  }
  AutoPlan plan;
  plan.tensor_bytes = total;
  for (const auto& g : groups) {
    const Option& c = g.options[g.chosen];
    plan.predicted_score += c.score;
    if (g.g->measured.empty()) {
      for (const auto& name : g.g->tensors) {
        plan.plan[name] = {c.scheme, "group " + g.g->name + ": not measured (outputs the pass does not run): " +
                                         scheme_name(c.scheme)};
        plan.params[c.scheme] += numel(decl.at(name)->shape);
      }
      continue;
    }
    std::string why = "group " + g.g->name + ": measured score (sum over the outputs of 1-corr, each in units of its int8-everywhere total) ";
    for (const auto& opt : g.options)
      why += std::string(scheme_name(opt.scheme)) + " " + score_text(opt.score) +
             (opt.scheme == Scheme::F16 && !g.g->measured.count(Scheme::F16) ? " (assumed)" : "") + ", ";
    why += g.step ? "upgraded to " + std::string(scheme_name(c.scheme)) + " at greedy step " + std::to_string(g.step) +
                        " (best score gain per byte within the budget)"
                  : "kept at its smallest precision " + std::string(scheme_name(c.scheme)) +
                        " (no upgrade fit the budget or lowered its score)";
    for (const auto& name : g.g->tensors) {
      plan.plan[name] = {c.scheme, why};
      plan.params[c.scheme] += numel(decl.at(name)->shape);
    }
  }
  return plan;
}

}  // namespace vge::quant
