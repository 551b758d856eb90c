#include "ops/ref/reference.h"

#include <cmath>

namespace vge::ref {

float gelu(float x) { return float(0.5 * double(x) * (1.0 + std::erf(double(x) / std::sqrt(2.0)))); }
float sigmoid(float x) { return float(1.0 / (1.0 + std::exp(-double(x)))); }

}  // namespace vge::ref
