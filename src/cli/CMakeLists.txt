# cli: the `vggt-edge` program; one file per subcommand.
add_executable(vggt-edge
  main.cpp
  stop_signals.cpp  # SIGINT / SIGTERM: stop at a safe point, clean up, exit 130 / 143
  cmd_info.cpp
  cmd_bench.cpp
  bench_gemm.cpp
  bench_attention.cpp
  bench_conv.cpp
  bench_model.cpp
  bench_embed.cpp
  bench_reference.cpp  # the benches' CPU references (OpenBLAS, OpenMP, host ISA)
  cmd_selfcheck.cpp
  # --- evaluation issue ---
  cmd_eval.cpp
  cmd_sweep.cpp
  # --- selection issue ---
  cmd_select.cpp
  bench_kcenter.cpp
  # --- model issue ---
  cmd_infer.cpp
  # --- quantization issue ---
  cmd_quantize.cpp
  # --- profiler issue ---
  cmd_profile.cpp
)
target_include_directories(vggt-edge PRIVATE ${PROJECT_SOURCE_DIR}/src)
# OpenBLAS, the benches' CPU reference, is opened at run time (bench_reference.cpp), not linked.
target_link_libraries(vggt-edge PRIVATE vge_model vge_ops vge_ops_ref CLI11::CLI11 Eigen3::Eigen OpenMP::OpenMP_CXX ${CMAKE_DL_LIBS})
# `--version` names the revision it was built from (a clone without .git: "unknown"). Configure
# re-runs when HEAD moves, so the name follows commits.
find_package(Git QUIET)
if(GIT_FOUND AND EXISTS ${PROJECT_SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --abbrev=10
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE VGGT_EDGE_GIT_REVISION
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  foreach(f HEAD logs/HEAD)
    if(EXISTS ${PROJECT_SOURCE_DIR}/.git/${f})
      set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/.git/${f})
    endif()
  endforeach()
endif()
if(VGGT_EDGE_GIT_REVISION)
  set_source_files_properties(main.cpp PROPERTIES COMPILE_DEFINITIONS VGGT_EDGE_GIT_REVISION="${VGGT_EDGE_GIT_REVISION}")
endif()
# The program lives at build/vggt-edge (the README's path), not build/src/cli/.
set_target_properties(vggt-edge PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(vggt-edge PRIVATE vge_select)  # selection issue: `select`, `bench kcenter`
target_link_libraries(vggt-edge PRIVATE vge_eval)  # evaluation issue: `eval`, `sweep`
target_link_libraries(vggt-edge PRIVATE vge_quant)  # quantization issue: `quantize`, `bench gemm --weights`
target_link_libraries(vggt-edge PRIVATE vge_profile)  # profiler issue: `profile`
# --- main job issue ---: `reconstruct` and `demo` (the pipeline library does the work)
target_sources(vggt-edge PRIVATE cmd_reconstruct.cpp cmd_demo.cpp)
target_link_libraries(vggt-edge PRIVATE vge_pipeline)
# The sample sequence `vggt-edge demo` runs on by default (data/demo/, shipped in the repository).
target_compile_definitions(vggt-edge PRIVATE VGGT_EDGE_DEMO_DATA="${PROJECT_SOURCE_DIR}/data/demo/tum_fr3_office_sg17")
# `bench embed --reference` finds tools/reference/official_dino.py beside build/, else here.
target_compile_definitions(vggt-edge PRIVATE VGGT_EDGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# --- viewer issue ---: `view` (and `reconstruct --view`, through the pipeline)
target_sources(vggt-edge PRIVATE cmd_view.cpp)
target_link_libraries(vggt-edge PRIVATE vge_view)
# --- speed issue ---: `warmup` (first-run shader compilation ahead of time)
target_sources(vggt-edge PRIVATE cmd_warmup.cpp)
