# profile: the shader profiler behind `vggt-edge profile` (issue 9) — per-dispatch GPU
# timestamps aggregated by op and shape, the device's roofline from microbenchmarks
# (shaders/roof_*.comp), Chrome trace-event export and profile-to-profile comparison.
add_library(vge_profile STATIC
  op_stats.cpp
  roofline.cpp
  trace_events.cpp
  profile_data.cpp
  compare.cpp
  report_text.cpp
  op_workloads.cpp
  profile_run.cpp)
target_include_directories(vge_profile PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(vge_profile PUBLIC vge_model vge_ops vge_runtime nlohmann_json::nlohmann_json)
