// Scalar activations shared by the elementwise shader and fused epilogues.
// Each matches the PyTorch op named beside it (fp32).
#ifndef VGE_ACTIVATIONS_GLSL
#define VGE_ACTIVATIONS_GLSL

// erf with |error| < 1.2e-7 (Numerical Recipes erfc Chebyshev fit); GLSL has no erf.
float vge_erf(float x) {
  float z = abs(x);
  float t = 1.0 / (1.0 + 0.5 * z);
  float r = t * exp(-z * z - 1.26551223 +
                    t * (1.00002368 +
                    t * (0.37409196 +
                    t * (0.09678418 +
                    t * (-0.18628806 +
                    t * (0.27886807 +
                    t * (-1.13520398 +
                    t * (1.48851587 +
                    t * (-0.82215223 +
                    t * 0.17087277)))))))));
  return x >= 0.0 ? 1.0 - r : r - 1.0;
}

// torch.nn.GELU() (approximate='none'): x * 0.5 * (1 + erf(x / sqrt(2))).
float vge_gelu(float x) { return 0.5 * x * (1.0 + vge_erf(x * 0.70710678118654752)); }

// torch.sigmoid
float vge_sigmoid(float x) { return 1.0 / (1.0 + exp(-x)); }

#endif
