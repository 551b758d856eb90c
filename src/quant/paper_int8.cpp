#include "quant/paper_int8.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "io/atomic_file.h"
#include "io/output_rule.h"
#include "io/safetensors.h"
#include "io/safetensors_writer.h"
#include "io/staged_output_dir.h"
#include "vggt_edge/interrupt.h"

namespace vge::quant {

namespace fs = std::filesystem;

namespace {

enum class MeanKind { None, Scalar, Channel };
const char* mean_kind_name(MeanKind m) { return m == MeanKind::None ? "none" : m == MeanKind::Scalar ? "scalar" : "channel"; }

int channel_axis(const Shape& s) {
  if (s.size() <= 1) return -1;
  if (s.size() == 2) return 0;
  return int(std::max_element(s.begin(), s.end()) - s.begin());  // first of the largest
}

struct Stats {
  double mean = 0, second = 0, var = 0, outlier_ratio = 0;
};

Stats stats_of(const std::vector<float>& w, double sigmas) {
  Stats st;
  double sum = 0, sum2 = 0;
  for (float v : w) {
    sum += v;
    sum2 += double(v) * v;
  }
  const double n = double(w.size());
  st.mean = sum / n;
  st.second = sum2 / n;
  st.var = std::max(0.0, st.second - st.mean * st.mean);
  const double lim = sigmas * std::sqrt(st.var);
  size_t out = 0;
  for (float v : w) out += std::fabs(v - st.mean) > lim;
  st.outlier_ratio = double(out) / n;
  return st;
}

template <class T>
io::TensorBytes tensor_bytes(const std::string& name, DType dt, Shape shape, const std::vector<T>& v) {
  return {name, dt, std::move(shape), std::as_bytes(std::span<const T>(v))};
}

std::string file_for(const std::string& name) { return "tensors/" + name + ".safetensors"; }

}  // namespace

PaperInt8Report quantize_paper_int8(const fs::path& in, const fs::path& out_dir, const PaperInt8Options& o) {
  const auto t0 = std::chrono::steady_clock::now();
  io::note_input(in);
  io::SafetensorsFile src(in);
  // The folder appears only when complete (a killed run leaves no half folder that looks done).
  io::StagedOutputDir staged(out_dir, o.overwrite, "manifest.json");
  const fs::path stage = staged.staging();
  fs::create_directories(stage / "tensors");
  nlohmann::ordered_json manifest;
  manifest["scheme"] = "paper-int8";
  manifest["source"] = in.filename().string();
  manifest["options"] = {{"fp32_names", o.fp32_names},           {"min_params", o.min_params},
                         {"min_variance", o.min_variance},       {"outlier_sigma", o.outlier_sigma},
                         {"max_outlier_ratio", o.max_outlier_ratio}, {"mean_threshold", o.mean_threshold},
                         {"per_tensor_scale", o.per_tensor_scale}};
  auto& entries = manifest["tensors"] = nlohmann::ordered_json::array();
  PaperInt8Report rep;
  std::vector<float> w;
  size_t done = 0;
  for (const auto& name : src.names()) {
    const auto& info = src.info(name);
    const int64_t n = info.numel();
    rep.total_params += n;
    w.resize(size_t(n));
    src.read_f32(name, w);
    nlohmann::ordered_json e{{"name", name}, {"shape", info.shape}};

    std::string reason;
    for (const auto& key : o.fp32_names)
      if (name.find(key) != std::string::npos) {
        reason = "name contains '" + key + "'";
        break;
      }
    Stats st;
    if (reason.empty()) {
      st = stats_of(w, o.outlier_sigma);
      if (n < o.min_params) reason = "fewer than min_params values";
      else if (st.var < o.min_variance) reason = "variance below min_variance";
      else if (st.outlier_ratio > o.max_outlier_ratio) reason = "outlier ratio above max_outlier_ratio";
      e["variance"] = st.var;
      e["outlier_ratio"] = st.outlier_ratio;
    }

    std::vector<io::TensorBytes> parts;
    std::vector<int8_t> q;
    std::vector<float> scale, mean;
    if (!reason.empty()) {
      e["precision"] = "fp32";
      e["reason"] = reason;
      e["reconstruct"] = "fp32";
      parts.push_back(tensor_bytes("value", DType::F32, info.shape, w));
      rep.fp32_params += n;
    } else {
      const int axis = o.per_tensor_scale ? -1 : channel_axis(info.shape);
      const int64_t C = axis < 0 ? 1 : info.shape[size_t(axis)];
      int64_t inner = 1;
      for (size_t d = size_t(axis + 1); axis >= 0 && d < info.shape.size(); ++d) inner *= info.shape[d];
      auto chan = [&](int64_t i) { return axis < 0 ? 0 : (i / inner) % C; };
      // Mean-residual choice on E[R²] (variance itself is shift-invariant).
      std::vector<double> cmean(size_t(C), 0.0);
      for (int64_t i = 0; i < n; ++i) cmean[size_t(chan(i))] += w[size_t(i)];
      double cm2 = 0;
      for (auto& m : cmean) {
        m /= double(n / C);
        cm2 += m * m;
      }
      const double e_scalar = st.second - st.mean * st.mean, e_channel = st.second - cm2 / double(C);
      MeanKind mk = MeanKind::None;
      if (st.second > 0 && 1.0 - e_scalar / st.second >= o.mean_threshold) mk = MeanKind::Scalar;
      else if (st.second > 0 && 1.0 - e_channel / st.second >= o.mean_threshold) mk = MeanKind::Channel;
      auto mu = [&](int64_t i) -> float {
        return mk == MeanKind::None ? 0.f : mk == MeanKind::Scalar ? float(st.mean) : float(cmean[size_t(chan(i))]);
      };
      scale.assign(size_t(C), 0.f);
      for (int64_t i = 0; i < n; ++i) scale[size_t(chan(i))] = std::max(scale[size_t(chan(i))], std::fabs(w[size_t(i)] - mu(i)));
      for (auto& s : scale) s /= 127.f;
      q.resize(size_t(n));
      for (int64_t i = 0; i < n; ++i) {
        const float s = scale[size_t(chan(i))];
        q[size_t(i)] = int8_t(s > 0 ? std::clamp(int(std::nearbyint((w[size_t(i)] - mu(i)) / s)), -127, 127) : 0);
      }
      parts.push_back(tensor_bytes("q", DType::I8, info.shape, q));
      parts.push_back(tensor_bytes("scale", DType::F32, {C}, scale));
      if (mk == MeanKind::Scalar) mean = {float(st.mean)};
      if (mk == MeanKind::Channel) mean.assign(cmean.begin(), cmean.end());
      if (!mean.empty()) parts.push_back(tensor_bytes("mean", DType::F32, {int64_t(mean.size())}, mean));
      e["precision"] = "int8";
      e["channel_axis"] = axis;
      e["scale"] = axis < 0 ? "tensor" : "channel";
      e["mean"] = mean_kind_name(mk);
      e["reconstruct"] = "fp16";
      rep.int8_params += n;
      ++rep.int8_tensors;
    }
    const fs::path file = stage / file_for(name);
    io::write_safetensors(file, parts);
    e["file"] = file_for(name);
    e["bytes"] = fs::file_size(file);
    rep.disk_bytes += fs::file_size(file);
    entries.push_back(std::move(e));
    src.drop_pages(name);
    if (o.progress) o.progress(++done, src.size(), name);
    throw_if_stopped("quantizing " + name);
  }
  rep.tensors = src.size();
  manifest["totals"] = {{"parameters", rep.total_params}, {"int8_parameters", rep.int8_params},
                        {"fp32_parameters", rep.fp32_params}, {"int8_tensors", rep.int8_tensors},
                        {"tensors", rep.tensors}, {"tensor_file_bytes", rep.disk_bytes}};
  try {
    io::write_file_atomic(stage / "manifest.json", manifest.dump(1) + "\n");
    rep.disk_bytes += fs::file_size(stage / "manifest.json");
    staged.commit();
  } catch (const io::IoError& e) {
    throw io::IoError(staged.explain_failure(e.what()));
  }
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

void reconstruct_paper_int8(const fs::path& dir, const fs::path& out_file, bool overwrite) {
  io::note_input(dir);
  std::ifstream mf(dir / "manifest.json");
  if (!mf) throw Error((dir / "manifest.json").string() + ": cannot open (not a paper-int8 folder?)");
  const auto manifest = nlohmann::json::parse(mf);
  if (manifest.value("scheme", "") != "paper-int8") throw Error((dir / "manifest.json").string() + ": not paper-int8");
  std::vector<io::TensorDecl> decls;
  for (const auto& e : manifest["tensors"])
    decls.push_back({e["name"].get<std::string>(), e["reconstruct"] == "fp16" ? DType::F16 : DType::F32,
                     e["shape"].get<Shape>()});
  io::SafetensorsWriter out(out_file, decls, {{"vggt_edge.reconstructed_from", "paper-int8"}}, overwrite);
  for (const auto& e : manifest["tensors"]) {
    const std::string name = e["name"];
    io::SafetensorsFile f(dir / e["file"].get<std::string>());
    if (e["precision"] == "fp32") {
      out.write_f32(name, f.to_f32("value"));
      continue;
    }
    const Shape shape = e["shape"].get<Shape>();
    const int axis = e["channel_axis"].get<int>();
    const auto qb = f.data("q");
    const auto scale = f.to_f32("scale");
    const auto mean = f.contains("mean") ? f.to_f32("mean") : std::vector<float>{};
    const int64_t n = numel(shape), C = int64_t(scale.size());
    int64_t inner = 1;
    for (size_t d = size_t(axis + 1); axis >= 0 && d < shape.size(); ++d) inner *= shape[d];
    std::vector<float> w(static_cast<size_t>(n));
    for (int64_t i = 0; i < n; ++i) {
      const int64_t c = axis < 0 ? 0 : (i / inner) % C;
      const float mu = mean.empty() ? 0.f : mean.size() == 1 ? mean[0] : mean[size_t(c)];
      w[size_t(i)] = float(static_cast<int8_t>(qb[size_t(i)])) * scale[size_t(c)] + mu;
    }
    out.write_f32(name, w);
  }
  out.commit();
}

}  // namespace vge::quant
