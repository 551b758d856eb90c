# libFuzzer targets for the file parsers (included only with -DVGGT_EDGE_FUZZ=ON; run them with
# tools/fuzz.sh). The top-level CMakeLists instruments every library; these link libFuzzer's
# main. Each target links only the host-only libraries its parser lives in: no Vulkan.
set(vge_fuzz_targets)

function(vge_add_fuzz_target name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp ${F_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set(vge_fuzz_targets ${vge_fuzz_targets} ${name} PARENT_SCOPE)
endfunction()

vge_add_fuzz_target(fuzz_safetensors LIBS vge_io)
vge_add_fuzz_target(fuzz_quantized_file LIBS vge_quant)
vge_add_fuzz_target(fuzz_config_json LIBS vge_model_io)
vge_add_fuzz_target(fuzz_tum_trajectory LIBS vge_io)
vge_add_fuzz_target(fuzz_slam_dataset LIBS vge_io)
vge_add_fuzz_target(fuzz_colmap LIBS vge_io)
vge_add_fuzz_target(fuzz_colmap_binary LIBS vge_io)
vge_add_fuzz_target(fuzz_ply LIBS vge_io)
vge_add_fuzz_target(fuzz_frame_list LIBS vge_io)
# vge_select needs the device (k-center on the GPU, DINOv2): the two host-only files of the
# embeddings format are compiled in instead.
vge_add_fuzz_target(fuzz_embeddings
  SOURCES ${PROJECT_SOURCE_DIR}/src/select/embeddings_file.cpp ${PROJECT_SOURCE_DIR}/src/select/embeddings.cpp
  LIBS vge_io nlohmann_json::nlohmann_json)

# `cmake --build <dir> --target vge_fuzz` builds them all and nothing else.
add_custom_target(vge_fuzz DEPENDS ${vge_fuzz_targets})
