#pragma once
// The fused-epilogue cases the GEMM tests (weight formats, fp16 activations) run each shape with.
namespace vge::test {

enum class Epi { Bias, BiasGelu, Relu, ResidualInPlace, BiasResidualGamma };

// Part of a test's name.
inline const char* epi_name(Epi e) {
  switch (e) {
    case Epi::Bias: return "bias";
    case Epi::BiasGelu: return "bias_gelu";
    case Epi::Relu: return "relu";
    case Epi::ResidualInPlace: return "residual_inplace";
    case Epi::BiasResidualGamma: return "bias_residual_gamma";
  }
  return "?";
}

}  // namespace vge::test
