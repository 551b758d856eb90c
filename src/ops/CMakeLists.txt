# ops: one thin wrapper per shader family; checks shapes, picks the variant,
# fills the named push-constant struct and records dispatches.
add_library(vge_ops STATIC
  row_chunks.cpp
  elementwise.cpp
  norm.cpp
  gemm.cpp
  gemm_weight.cpp
  kcenter.cpp
  attention.cpp
  attention_prep.cpp
  tokens.cpp
  adaln.cpp
  conv.cpp
  track_sampling.cpp)
target_link_libraries(vge_ops PUBLIC vge_runtime)

# Plain CPU references of every op (tests, selfcheck, benchmarks).
add_library(vge_ops_ref STATIC ref/reference.cpp)
target_include_directories(vge_ops_ref PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(vge_ops_ref PRIVATE Eigen3::Eigen)  # linear / layer_norm / softmax, in double
