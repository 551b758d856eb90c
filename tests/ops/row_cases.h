#pragma once
// Row shapes shared by the row-wise op tests (layer_norm, softmax): a fixed list of odd row
// counts and widths, and seeded random ones.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace vge::test {

struct RowCase {
  int64_t rows, C;
};
inline void PrintTo(const RowCase& c, std::ostream* os) { *os << c.rows << "x" << c.C; }
inline std::string row_name(const ::testing::TestParamInfo<RowCase>& p) {
  return "rows" + std::to_string(p.param.rows) + "_C" + std::to_string(p.param.C);
}
inline const auto kRowCases = ::testing::Values(RowCase{1, 1}, RowCase{1, 3}, RowCase{3, 7}, RowCase{33, 64},
                                                RowCase{257, 33}, RowCase{5, 1025}, RowCase{17, 1024},
                                                RowCase{9, 772});  // C % 4 == 0: the vec4 kernels

// Seeded random shapes next to the fixed lists: odd row counts and widths (the seed is logged
// by test_seed(), each shape by SCOPED_TRACE).
inline std::vector<RowCase> random_row_cases(uint32_t seed, int count) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int64_t> rows(0, 99), width(0, 699);
  std::vector<RowCase> out;
  for (int i = 0; i < count; ++i) out.push_back({2 * rows(rng) + 1, 2 * width(rng) + 1});
  return out;
}

// check(rows, C, seed) on four seeded random shapes, each traced with its shape and the seed.
template <class Check>
void check_random_row_cases(const std::string& what, uint32_t seed, Check check) {
  for (const auto& c : random_row_cases(seed, 4)) {
    SCOPED_TRACE(what + " " + std::to_string(c.rows) + "x" + std::to_string(c.C) + " seed " + std::to_string(seed));
    check(c.rows, c.C, seed + uint32_t(c.rows * 7919 + c.C));
  }
}

}  // namespace vge::test
