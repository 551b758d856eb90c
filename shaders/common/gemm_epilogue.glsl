// The fused epilogue of the GEMM shaders (gemm_rotate.comp, gemm_tiled.comp), after the fp32
// sum v = Σk X[m,k]·Ŵ[n,k] of one output:  (+ bias[n]) → GELU | ReLU → (· γ[n]) → (+ R[m, n]) → Y.
// The activation is a flag, not a specialization constant: one pipeline serves every layer of a
// weight format (on llvmpipe each pipeline costs 10-20 s of LLVM compilation on first use).
// Expects: pc.flags / pc.ldr / pc.ldy, and the buffers bias, gamma (fp32),
// res, y of element type YTYPE (float, or float16_t with YFMT_F16: R widened to fp32, the whole
// epilogue in fp32, Y rounded once at the store).
#ifndef VGE_GEMM_EPILOGUE_GLSL
#define VGE_GEMM_EPILOGUE_GLSL

const uint GEMM_HAS_BIAS = 1u;
const uint GEMM_HAS_MEAN = 2u;      // int8: Ŵ = q·s + μ
const uint GEMM_HAS_RESIDUAL = 4u;  // Y = R + ...
const uint GEMM_HAS_GAMMA = 8u;     // LayerScale γ
const uint GEMM_GELU = 16u;         // nn.GELU() (erf) after the bias
const uint GEMM_RELU = 32u;         // nn.ReLU() after the bias

// Column n's epilogue operands, loaded once for all the rows a thread stores in that column: on
// llvmpipe every storage load is a loop over the lanes, which per output cost as much as a
// K = 256 dot product (1B profile: ~10 ns per output of a 16576x256 int8 GEMM before the hoist).
struct GemmColumn {
  float bias;   // 0 without GEMM_HAS_BIAS
  float gamma;  // 1 without GEMM_HAS_GAMMA
};
GemmColumn gemm_column(uint n) {
  GemmColumn c;
  c.bias = (pc.flags & GEMM_HAS_BIAS) != 0u ? bias[n] : 0.0;
  c.gamma = (pc.flags & GEMM_HAS_GAMMA) != 0u ? gamma[n] : 1.0;
  return c;
}

void gemm_store_column(uint m, uint n, float v, GemmColumn c) {
  v += c.bias;
  if ((pc.flags & GEMM_GELU) != 0u) v = vge_gelu(v);
  if ((pc.flags & GEMM_RELU) != 0u) v = max(v, 0.0);
  v *= c.gamma;
  if ((pc.flags & GEMM_HAS_RESIDUAL) != 0u) v += float(res[m * pc.ldr + n]);
  y[m * pc.ldy + n] = YTYPE(v);
}

void gemm_store(uint m, uint n, float v) { gemm_store_column(m, n, v, gemm_column(n)); }

#endif
