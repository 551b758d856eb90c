// One aggregator step at VGGT-1B's real width (C = 1024, 16 heads of 64, qk-norm, 2D RoPE,
// LayerScale), 8 frames of 518² (1374 tokens each, 10992 in all): the frame block (attention
// within each frame) and the global block (attention over every token). At this size the fused
// QKV (129 MiB) is larger than one lavapipe binding and the block runs in two row chunks
// (model/layers/block.h), so the binding split and the chunking are both checked against a CPU
// reference. The reference is computed for a sample of query rows (all keys and values exactly),
// which keeps it to seconds: every row of the first and last chunk's edges, and rows inside.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "io/safetensors_writer.h"
#include "model/layers/block.h"
#include "ops/ref/reference.h"
#include "support/gpu_fixture.h"

namespace vge::test {
namespace {

constexpr int64_t kC = 1024, kHeads = 16, kD = 64, kHidden = 4096, kGrid = 37, kSpecial = 5;
constexpr int64_t kP = kSpecial + kGrid * kGrid, kFrames = 8;
constexpr float kEps = 1e-6f, kRopeBase = 100.f;

struct BlockParams {
  std::vector<float> n1w, n1b, qkv_w, qkv_b, qn, kn, proj_w, proj_b, ls1, n2w, n2b, fc1_w, fc1_b, fc2_w, fc2_b, ls2;
};

BlockParams random_params(uint32_t seed) {
  BlockParams p;
  const float ws = 1.f / std::sqrt(float(kC));
  p.n1w = random_floats(kC, seed + 1, 0.5f, 1.5f);
  p.n1b = random_floats(kC, seed + 2, -0.1f, 0.1f);
  p.qkv_w = random_floats(3 * kC * kC, seed + 3, -ws, ws);
  p.qkv_b = random_floats(3 * kC, seed + 4, -0.1f, 0.1f);
  p.qn = random_floats(2 * kD, seed + 5, 0.5f, 1.5f);
  p.kn = random_floats(2 * kD, seed + 6, 0.5f, 1.5f);
  p.proj_w = random_floats(kC * kC, seed + 7, -ws, ws);
  p.proj_b = random_floats(kC, seed + 8, -0.1f, 0.1f);
  p.ls1 = random_floats(kC, seed + 9, 0.05f, 0.2f);
  p.n2w = random_floats(kC, seed + 10, 0.5f, 1.5f);
  p.n2b = random_floats(kC, seed + 11, -0.1f, 0.1f);
  p.fc1_w = random_floats(kHidden * kC, seed + 12, -ws, ws);
  p.fc1_b = random_floats(kHidden, seed + 13, -0.1f, 0.1f);
  p.fc2_w = random_floats(kC * kHidden, seed + 14, -0.5f * ws, 0.5f * ws);
  p.fc2_b = random_floats(kC, seed + 15, -0.1f, 0.1f);
  p.ls2 = random_floats(kC, seed + 16, 0.05f, 0.2f);
  return p;
}

// The block's tensors under the official names (qk-norm params are LayerNorm(head_dim)).
std::filesystem::path write_block(const BlockParams& p, const std::string& tag) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("vge_block_" + tag + "_" + std::to_string(::getpid()) + ".safetensors");
  std::vector<float> qnw(p.qn.begin(), p.qn.begin() + kD), qnb(p.qn.begin() + kD, p.qn.end());
  std::vector<float> knw(p.kn.begin(), p.kn.begin() + kD), knb(p.kn.begin() + kD, p.kn.end());
  auto t = [](const std::string& n, Shape s, const std::vector<float>& v) {
    return io::TensorBytes{"blk." + n, DType::F32, std::move(s), std::as_bytes(std::span<const float>(v))};
  };
  const std::vector<io::TensorBytes> tensors = {
      t("norm1.weight", {kC}, p.n1w), t("norm1.bias", {kC}, p.n1b), t("attn.qkv.weight", {3 * kC, kC}, p.qkv_w),
      t("attn.qkv.bias", {3 * kC}, p.qkv_b), t("attn.q_norm.weight", {kD}, qnw), t("attn.q_norm.bias", {kD}, qnb),
      t("attn.k_norm.weight", {kD}, knw), t("attn.k_norm.bias", {kD}, knb), t("attn.proj.weight", {kC, kC}, p.proj_w),
      t("attn.proj.bias", {kC}, p.proj_b), t("ls1.gamma", {kC}, p.ls1), t("norm2.weight", {kC}, p.n2w),
      t("norm2.bias", {kC}, p.n2b), t("mlp.fc1.weight", {kHidden, kC}, p.fc1_w), t("mlp.fc1.bias", {kHidden}, p.fc1_b),
      t("mlp.fc2.weight", {kC, kHidden}, p.fc2_w), t("mlp.fc2.bias", {kC}, p.fc2_b), t("ls2.gamma", {kC}, p.ls2)};
  io::write_safetensors(path, tensors);
  return path;
}

// The reference block output for `rows` (indices into x's `tokens` rows), attention over the
// tokens [0, tokens) of x, whose RoPE positions repeat every kP tokens.
std::vector<std::vector<float>> reference_rows(const BlockParams& p, const std::vector<float>& x, int64_t tokens,
                                               int64_t first_token, const std::vector<int64_t>& rows) {
  const std::span<const float> xs(x.data() + first_token * kC, size_t(tokens * kC));
  std::vector<float> xn(size_t(tokens * kC)), qkv(size_t(tokens * 3 * kC));
  ref::layer_norm(xs, p.n1w, p.n1b, tokens, kC, kEps, xn);
  // Keys and values of every token; queries only of the rows checked (the rest stay 0: unused).
  std::vector<float> kv(size_t(tokens * 2 * kC)), q(kC);
  const std::span<const float> kv_w(p.qkv_w.data() + kC * kC, size_t(2 * kC * kC)), kv_b(p.qkv_b.data() + kC, size_t(2 * kC));
  ref::linear(xn, kv_w, kv_b, tokens, 2 * kC, kC, kv);
  for (int64_t t = 0; t < tokens; ++t) std::copy_n(kv.begin() + t * 2 * kC, 2 * kC, qkv.begin() + t * 3 * kC + kC);
  for (int64_t r : rows) {
    const int64_t t = r - first_token;
    ref::linear(std::span<const float>(xn.data() + t * kC, kC), std::span<const float>(p.qkv_w.data(), size_t(kC * kC)),
                std::span<const float>(p.qkv_b.data(), kC), 1, kC, kC, q);
    std::copy(q.begin(), q.end(), qkv.begin() + t * 3 * kC);
  }
  ref::qk_norm_rope(qkv, tokens, kHeads, kD, p.qn, p.kn, 1e-5f, true, kRopeBase, kP, kSpecial, kGrid);
  std::vector<std::vector<float>> out;
  const double scale = 1.0 / std::sqrt(double(kD));
  for (int64_t r : rows) {
    const int64_t t = r - first_token;
    std::vector<float> att(kC);
    for (int64_t h = 0; h < kHeads; ++h) {
      const float* q = &qkv[size_t(t * 3 * kC + h * kD)];
      std::vector<double> s(static_cast<size_t>(tokens));
      double m = -1e300;
      for (int64_t j = 0; j < tokens; ++j) {
        const float* k = &qkv[size_t(j * 3 * kC + kC + h * kD)];
        double dot = 0;
        for (int64_t i = 0; i < kD; ++i) dot += double(q[i]) * k[i];
        s[size_t(j)] = dot * scale;
        m = std::max(m, s[size_t(j)]);
      }
      double sum = 0;
      for (auto& v : s) sum += (v = std::exp(v - m));
      for (int64_t i = 0; i < kD; ++i) {
        double acc = 0;
        for (int64_t j = 0; j < tokens; ++j) acc += s[size_t(j)] * qkv[size_t(j * 3 * kC + 2 * kC + h * kD + i)];
        att[size_t(h * kD + i)] = float(acc / sum);
      }
    }
    std::vector<float> pr(kC), x1(kC), n2(kC), hid(kHidden), f2(kC);
    ref::linear(att, p.proj_w, p.proj_b, 1, kC, kC, pr);
    for (int64_t c = 0; c < kC; ++c) x1[size_t(c)] = x[size_t(r * kC + c)] + p.ls1[size_t(c)] * pr[size_t(c)];
    ref::layer_norm(x1, p.n2w, p.n2b, 1, kC, kEps, n2);
    ref::linear(n2, p.fc1_w, p.fc1_b, 1, kHidden, kC, hid, true);
    ref::linear(hid, p.fc2_w, p.fc2_b, 1, kC, kHidden, f2);
    for (int64_t c = 0; c < kC; ++c) x1[size_t(c)] += p.ls2[size_t(c)] * f2[size_t(c)];
    out.push_back(x1);
  }
  return out;
}

class BlockRealWidth : public ::testing::Test {
 protected:
  void run(bool global, const std::vector<int64_t>& rows) {
    Context& ctx = context();
    const uint32_t seed = test_seed();
    const BlockParams p = random_params(seed);
    const auto path = write_block(p, global ? "global" : "frame");
    auto file = std::make_shared<io::SafetensorsFile>(path);
    std::filesystem::remove(path);  // the mapping keeps the bytes
    model::Weights w(ctx, file);
    const model::Block block = model::Block::load(w, "blk", kC, kHeads, kEps, true, true);
    const int64_t M = kFrames * kP;
    auto xh = random_floats(size_t(M * kC), seed + 100, -2.f, 2.f);
    Tensor x = Tensor::from_host(ctx, {kFrames, kP, kC}, xh.data(), "x");
    const int64_t max_pos = kGrid + 1;
    const auto table = ops::rope_table(kD, max_pos, kRopeBase);
    const Tensor& rope_t = w.derived("rope", {int64_t(table.size())}, table);
    const model::RopeContext rope{&rope_t, max_pos, {kP, kSpecial, kGrid}};
    model::BlockWorkspace ws(ctx, M, kC, kHidden, kP);
    ASSERT_LT(ws.chunk_rows, M) << "the block must run in more than one chunk";
    if (ctx.caps().max_storage_buffer_range < (1ull << 30)) {
      ASSERT_GT(uint64_t(M) * 3 * kC * 4, ctx.caps().max_storage_buffer_range) << "QKV must pass one binding";
    }
    Recorder rec(ctx);
    block.forward(rec, global ? x.view().reshaped({1, M, kC}) : x.view(), ws, &rope);
    rec.run();
    const auto got = x.to_host(ctx);
    // One reference pass per attention group (all tokens, or one frame): its keys and values once.
    std::map<int64_t, std::vector<int64_t>> groups;
    for (int64_t r : rows) groups[global ? 0 : r / kP * kP].push_back(r);
    for (const auto& [first, members] : groups) {
      const auto want = reference_rows(p, xh, global ? M : kP, first, members);
      for (size_t i = 0; i < members.size(); ++i) {
        const int64_t r = members[i];
        expect_close(std::vector<float>(got.begin() + r * kC, got.begin() + (r + 1) * kC), want[i], 2e-4, 1e-9,
                     std::string(global ? "global" : "frame") + " block, token " + std::to_string(r));
      }
    }
  }
};

TEST_F(BlockRealWidth, FrameBlockOnEightFramesOf518Squared) {
  // Frame 4 (the last of the first chunk) and frame 5 (the first of the second).
  run(false, {4 * kP, 4 * kP + 700, 5 * kP - 1, 5 * kP, 5 * kP + 1, 6 * kP - 1});
}

TEST_F(BlockRealWidth, GlobalBlockOverAllTokensOfEightFrames) {
  // Rows at the chunk boundary (8192), past the first binding of QKV (10922), and the last.
  run(true, {0, 3, 1374, 8191, 8192, 8193, 10921, 10922, 10991});
}

}  // namespace
}  // namespace vge::test
