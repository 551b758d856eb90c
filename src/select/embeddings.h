#pragma once
// Frame embeddings: one row of D floats per frame, the input of every selection
// strategy. Distances between frames are Euclidean distances between rows.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace vge::select {

struct Embeddings {
  int64_t n = 0;                   // frames
  int64_t dim = 0;                 // D
  std::vector<float> data;         // [n, dim] row-major
  std::string method;              // which embedder produced them (reported, stored in files)
  std::vector<std::string> names;  // frame names, [n] or empty when unknown

  std::span<const float> row(int64_t i) const { return {data.data() + i * dim, size_t(dim)}; }
  const float* row_ptr(int64_t i) const { return data.data() + i * dim; }
};

// Throws vge::Error (prefixed by `what`) unless data has n*dim finite values and names is empty or [n].
void validate(const Embeddings& e, const std::string& what);

// ||a - b||² accumulated in double (the CPU reference of the GPU distances).
double squared_distance(const float* a, const float* b, int64_t dim);

// max_i min_{c in centres} ||x_i - x_c||: how far the worst-covered frame is from the selection.
double covering_radius(const Embeddings& e, std::span<const int64_t> centres);

}  // namespace vge::select
