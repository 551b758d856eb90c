# ops: one op, four files — shaders/<op>.comp, src/ops/<op>.{h,cpp} (checks shapes, picks the
# variant, fills the named push-constant struct and records dispatches), its CPU reference
# src/ops/ref/<op>.cpp and its test tests/ops/test_<op>.cpp. The GEMM is one op of several
# kernels (shaders/gemm*.comp). Shared by all: common.h and row_chunks.{h,cpp}.
add_library(vge_ops STATIC
  row_chunks.cpp
  elementwise.cpp
  layer_norm.cpp
  softmax.cpp
  gemm.cpp
  gemm_weight.cpp
  kcenter.cpp
  attention.cpp
  qk_norm_rope.cpp
  patch_im2col.cpp
  assemble_tokens.cpp
  copy_rows.cpp
  adaln_modulate.cpp
  conv2d.cpp
  conv_transpose2d.cpp
  resize_bilinear.cpp
  avg_pool2x2_nhwc.cpp
  sample_points_bilinear.cpp
  corr_sample.cpp)
target_link_libraries(vge_ops PUBLIC vge_runtime)

# Plain CPU references of every op (tests, selfcheck, benchmarks), declared in ref/reference.h.
add_library(vge_ops_ref STATIC
  ref/elementwise.cpp
  ref/gemm.cpp
  ref/layer_norm.cpp
  ref/softmax.cpp
  ref/attention.cpp
  ref/qk_norm_rope.cpp
  ref/patch_im2col.cpp
  ref/adaln_modulate.cpp
  ref/conv2d.cpp
  ref/conv_transpose2d.cpp
  ref/resize_bilinear.cpp
  ref/avg_pool2x2_nhwc.cpp
  ref/sample_points_bilinear.cpp
  ref/corr_sample.cpp
  ref/kcenter.cpp
  ref/nhwc_layout.cpp)
target_include_directories(vge_ops_ref PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(vge_ops_ref PRIVATE Eigen3::Eigen)  # linear / layer_norm / softmax, in double
