find_package(GTest REQUIRED)
include(GoogleTest)

# One test binary per src/ library; each runs with the Vulkan validation layer on
# (VGGT_EDGE_VALIDATE=1) and fails on any validation message (tests/support).
add_library(vge_test_support STATIC support/test_main.cpp support/gpu_fixture.cpp)
target_include_directories(vge_test_support PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(vge_test_support PUBLIC vge_runtime GTest::gtest)
target_compile_definitions(vge_test_support PUBLIC VGE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

function(vge_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE vge_test_support)
  gtest_discover_tests(${name}
    PROPERTIES ENVIRONMENT "VGGT_EDGE_VALIDATE=1"
    DISCOVERY_TIMEOUT 60)
endfunction()

vge_add_test(test_runtime runtime/test_device_select.cpp runtime/test_memory.cpp runtime/test_recorder.cpp)
vge_add_test(test_ops ops/test_elementwise.cpp ops/test_norm.cpp ops/test_gemm.cpp ops/test_attention.cpp ops/test_tokens.cpp)
target_link_libraries(test_ops PRIVATE vge_ops vge_ops_ref)
target_link_libraries(test_runtime PRIVATE vge_ops)

# --- evaluation issue tests ---
# --- selection issue tests ---
vge_add_test(test_select select/test_sampling.cpp select/test_kmeans.cpp select/test_kcenter.cpp
             select/test_online_kcenter.cpp select/test_embeddings_file.cpp select/test_weightfree_embedder.cpp
             select/test_frames.cpp select/test_select.cpp ops/test_kcenter.cpp)
target_link_libraries(test_select PRIVATE vge_select)
# --- model issue tests ---
vge_add_test(test_model_forward model/test_forward_tiny_a.cpp)
target_link_libraries(test_model_forward PRIVATE vge_model)
vge_add_test(test_safetensors io/test_safetensors.cpp io/test_safetensors_writer.cpp io/test_safetensors_dtype.cpp
             io/test_safetensors_fixture.cpp)
target_link_libraries(test_safetensors PRIVATE vge_io)
vge_add_test(test_model_io model/test_config.cpp model/test_checkpoint_spec.cpp model/test_checkpoint_validate.cpp
             model/test_random_checkpoint.cpp)
target_link_libraries(test_model_io PRIVATE vge_model_io)
# test_random_checkpoint runs the tool as a program.
add_dependencies(test_model_io make_random_checkpoint)
target_compile_definitions(test_model_io PRIVATE VGE_RANDOM_CHECKPOINT_TOOL="$<TARGET_FILE:make_random_checkpoint>")
