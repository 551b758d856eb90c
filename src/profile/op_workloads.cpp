#include "profile/op_workloads.h"

#include <map>
#include <random>
#include <sstream>

#include "ops/attention.h"
#include "ops/conv2d.h"
#include "ops/elementwise.h"
#include "ops/gemm.h"
#include "ops/layer_norm.h"
#include "ops/softmax.h"
#include "runtime/context.h"
#include "runtime/tensor.h"
#include "vggt_edge/error.h"

namespace vge::profile {

namespace {

// "1374x3072x1024" -> {1374, 3072, 1024}; empty -> the default.
std::vector<int64_t> parse_dims(const std::string& op, const std::string& text, const std::vector<int64_t>& dflt,
                                const char* form) {
  if (text.empty()) return dflt;
  std::vector<int64_t> d;
  bool ok = true;
  std::stringstream ss(text);
  std::string part;
  while (ok && std::getline(ss, part, 'x')) {
    size_t used = 0;
    int64_t v = 0;
    try {
      v = std::stoll(part, &used);
    } catch (const std::exception&) {
      ok = false;
    }
    ok = ok && used == part.size() && v > 0;
    d.push_back(v);
  }
  if (!ok || d.size() != dflt.size())
    throw UsageError("--shape " + text + " for --op " + op + ": expected " + form + " (positive integers)");
  return d;
}

std::string join(const std::vector<int64_t>& d) {
  std::string s;
  for (size_t i = 0; i < d.size(); ++i) s += (i ? "x" : "") + std::to_string(d[i]);
  return s;
}

std::vector<float> random_values(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);  // fixed seeds: the same inputs every run
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  std::vector<float> v(n);
  for (auto& x : v) x = u(rng);
  return v;
}

std::shared_ptr<Tensor> random_tensor(Context& ctx, Shape shape, uint32_t seed, const std::string& name) {
  const auto v = random_values(size_t(numel(shape)), seed);
  return std::make_shared<Tensor>(Tensor::from_host(ctx, shape, v.data(), name));
}

std::shared_ptr<Tensor> empty_tensor(Context& ctx, Shape shape, const std::string& name) {
  return std::make_shared<Tensor>(ctx, shape, DType::F32, name);
}

using Factory = std::function<OpWorkload(Context&, const std::string& op, const std::string& shape)>;

OpWorkload linear(Context& ctx, const std::string& op, const std::string& text) {
  const auto d = parse_dims(op, text, {1374, 3072, 1024}, "MxNxK");
  const int64_t M = d[0], N = d[1], K = d[2];
  auto x = random_tensor(ctx, {M, K}, 1, "x"), b = random_tensor(ctx, {N}, 3, "b");
  auto y = empty_tensor(ctx, {M, N}, "y");
  const auto wh = random_values(size_t(N * K), 2);
  auto w = std::make_shared<ops::GemmWeightTensors>(ops::upload_weight_f32(ctx, wh.data(), N, K, "w"));
  return {op, join(d), [x, b, y, w](Recorder& rec) {
            const TensorView bv = b->view();
            ops::linear(rec, *x, w->weight, &bv, *y);
          }};
}

OpWorkload attention(Context& ctx, const std::string& op, const std::string& text) {
  const auto d = parse_dims(op, text, {1, 1374, 16, 64}, "BxNxHxD");
  const int64_t B = d[0], N = d[1], H = d[2], D = d[3];
  auto qkv = random_tensor(ctx, {B, N, 3 * H * D}, 7, "qkv");
  auto o = empty_tensor(ctx, {B, N, H * D}, "o");
  return {op, join(d), [qkv, o, H](Recorder& rec) { ops::attention_qkv(rec, *qkv, H, *o); }};
}

OpWorkload conv(Context& ctx, const std::string& op, const std::string& text) {
  const auto d = parse_dims(op, text, {1, 37, 37, 256, 256}, "FxHxWxCxOC");
  const int64_t F = d[0], H = d[1], W = d[2], C = d[3], OC = d[4];
  auto x = random_tensor(ctx, {F, H, W, C}, 11, "x"), b = random_tensor(ctx, {OC}, 13, "b");
  auto w = random_tensor(ctx, {OC, 9 * C}, 12, "w");  // already in the im2col column order
  auto y = empty_tensor(ctx, {F, H, W, OC}, "y");
  return {op, join(d), [x, b, w, y](Recorder& rec) {
            const TensorView bv = b->view();
            ops::conv2d(rec, *x, *w, &bv, ops::Conv2dShape{}, *y);
          }};
}

OpWorkload rows_op(Context& ctx, const std::string& op, const std::string& text) {
  const bool ln = op == "layernorm";
  const auto d = parse_dims(op, text, ln ? std::vector<int64_t>{1374, 1024} : std::vector<int64_t>{1374, 1374}, "RxC");
  auto x = random_tensor(ctx, {d[0], d[1]}, 21, "x"), g = random_tensor(ctx, {d[1]}, 22, "gamma"),
       b = random_tensor(ctx, {d[1]}, 23, "beta");
  auto y = empty_tensor(ctx, {d[0], d[1]}, "y");
  if (ln) {
    return {op, join(d), [x, g, b, y](Recorder& rec) {
              const TensorView gv = g->view(), bv = b->view();
              ops::layer_norm(rec, *x, &gv, &bv, 1e-6f, *y);
            }};
  }
  return {op, join(d), [x, y](Recorder& rec) { ops::softmax(rec, *x, 0.125f, *y); }};
}

OpWorkload elementwise(Context& ctx, const std::string& op, const std::string& text) {
  const auto d = parse_dims(op, text, {1374 * 1024}, "N");
  auto a = random_tensor(ctx, {d[0]}, 31, "a"), b = random_tensor(ctx, {d[0]}, 32, "b");
  auto y = empty_tensor(ctx, {d[0]}, "y");
  if (op == "add") return {op, join(d), [a, b, y](Recorder& rec) { ops::add(rec, *a, *b, *y); }};
  return {op, join(d), [a, y](Recorder& rec) { ops::unary(rec, ops::Elementwise::Gelu, *a, *y); }};
}

const std::map<std::string, Factory>& factories() {
  static const std::map<std::string, Factory> f{
      {"linear", linear}, {"gemm", linear},       {"attention", attention}, {"conv", conv},
      {"layernorm", rows_op}, {"softmax", rows_op}, {"add", elementwise},     {"gelu", elementwise}};
  return f;
}

}  // namespace

std::vector<std::string> workload_ops() {
  std::vector<std::string> names;
  for (const auto& [name, f] : factories()) names.push_back(name);
  return names;
}

OpWorkload make_op_workload(Context& ctx, const std::string& op, const std::string& shape) {
  const auto it = factories().find(op);
  if (it == factories().end()) {
    std::string known;
    for (const auto& n : workload_ops()) known += (known.empty() ? "" : ", ") + n;
    throw UsageError("--op " + op + ": unknown op (known: " + known + ")");
  }
  return it->second(ctx, op, shape);
}

}  // namespace vge::profile
