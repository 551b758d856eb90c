#pragma once
// vggt/heads/track_modules/modules.py AttnBlock and CrossAttnBlock (nn.MultiheadAttention,
// batch_first, no mask) on token rows of the tracker's update transformer.
//
// Note the reference's residuals: both blocks overwrite x with norm1(x) and add the
// attention output to that normalised x (x = norm1(x); x = x + attn(x); x = x + mlp(norm2(x))).
//
// Sequences are described on a row-major [rows, C] tensor: sequence b, token t is row
// b * batch_step + t * token_step. Time attention (over the frames of a track, tracks
// stored track-major) is {tracks, S, S, 1}; space attention (over the tracks of a frame)
// is {S, tracks, 1, S}: both read the same rows, no permute.
#include <memory>
#include <string>

#include "model/layers/block.h"
#include "model/weights.h"
#include "runtime/recorder.h"
#include "runtime/tensor.h"

namespace vge::model::track {

struct SeqLayout {
  int64_t batches = 1, len = 0, batch_step = 0, token_step = 1;
};

// Scratch rows reused by every block of one update transformer (sized for the largest call).
struct AttnWorkspace {
  Tensor q, kv, attn, context, hidden;
  int64_t rows = 0;
  AttnWorkspace(Context& ctx, int64_t rows, int64_t C, int64_t hidden_dim);
};

// nn.MultiheadAttention(embed_dim, num_heads, batch_first=True): in_proj_weight [3E, E]
// (q, k, v rows), in_proj_bias [3E], out_proj.
struct MultiheadAttention {
  Linear in_proj;           // all of in_proj (self attention: one GEMM)
  Linear q_proj, kv_proj;   // its q rows and k|v rows (cross attention)
  Linear out_proj;
  int64_t dim = 0, heads = 0;
  std::shared_ptr<ops::GemmWeight> q_weight, kv_weight;  // owned views of the split (derived) weights

  static MultiheadAttention load(Weights& w, const std::string& prefix, int64_t dim, int64_t heads, bool split);
};

// modules.py AttnBlock: x [rows, C] in place (rows of `seq`).
struct AttnBlock {
  LayerNorm norm1, norm2;
  MultiheadAttention attn;
  Mlp mlp;

  static AttnBlock load(Weights& w, const std::string& prefix, int64_t dim, int64_t heads);
  void forward(Recorder& rec, const TensorView& x, const SeqLayout& seq, AttnWorkspace& ws) const;
};

// modules.py CrossAttnBlock: x attends to context; both laid out with the same batches.
struct CrossAttnBlock {
  LayerNorm norm1, norm_context, norm2;
  MultiheadAttention cross_attn;
  Mlp mlp;

  static CrossAttnBlock load(Weights& w, const std::string& prefix, int64_t dim, int64_t heads);
  void forward(Recorder& rec, const TensorView& x, const SeqLayout& seq, const TensorView& context,
               const SeqLayout& context_seq, AttnWorkspace& ws) const;
};

}  // namespace vge::model::track
