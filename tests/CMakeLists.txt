find_package(GTest REQUIRED)
include(GoogleTest)

# One test binary per src/ library; each runs with the Vulkan validation layer on
# (VGGT_EDGE_VALIDATE=1) and fails on any validation message (tests/support).
add_library(vge_test_support STATIC support/test_main.cpp support/gpu_fixture.cpp support/test_data.cpp)
target_include_directories(vge_test_support PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(vge_test_support PUBLIC vge_runtime GTest::gtest)
# Only support/test_data.cpp reads it: tests ask vge::test::data_dir(), which a bundle relocates.
target_compile_definitions(vge_test_support PRIVATE VGE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")

function(vge_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE vge_test_support)
  gtest_discover_tests(${name}
    PROPERTIES ENVIRONMENT "VGGT_EDGE_VALIDATE=1"
    DISCOVERY_TIMEOUT 60)
endfunction()

vge_add_test(test_runtime runtime/test_device_select.cpp runtime/test_memory.cpp runtime/test_recorder.cpp
             runtime/test_kernel_options.cpp runtime/test_recorder_sync.cpp runtime/test_recorder_errors.cpp
             runtime/test_lifetimes.cpp runtime/test_full_subgroups.cpp runtime/test_weights_release.cpp
             runtime/test_device_profile.cpp runtime/test_shader_registry.cpp)
# One test file per op (tests/ops/test_<op>.cpp; the GEMM's in four), plus the binding split across ops.
vge_add_test(test_ops ops/test_elementwise.cpp ops/test_layer_norm.cpp ops/test_softmax.cpp
         ops/test_gemm.cpp ops/test_gemm_weights.cpp ops/test_gemm_f16.cpp ops/test_gemm_coopmat.cpp
         ops/test_attention.cpp ops/test_qk_norm_rope.cpp ops/test_patch_im2col.cpp ops/test_assemble_tokens.cpp
         ops/test_copy_rows.cpp ops/test_adaln_modulate.cpp ops/test_conv2d.cpp ops/test_conv_transpose2d.cpp
         ops/test_resize_bilinear.cpp ops/test_avg_pool2x2_nhwc.cpp ops/test_sample_points_bilinear.cpp
         ops/test_corr_sample.cpp ops/test_large_bindings.cpp ops/test_kcenter.cpp ops/test_storage_reads.cpp
         ops/test_small_bindings.cpp)
target_link_libraries(test_ops PRIVATE vge_ops vge_ops_ref vge_quant)
target_link_libraries(test_runtime PRIVATE vge_ops vge_model)  # vge_model: test_weights_release
# Weights uploaded as on a discrete GPU: through a host buffer and staging instead of straight into
# mapped memory (ops/gemm_weight.cpp's two branches), every format and kernel.
add_test(NAME GemmWeightsStaged.EveryFormatThroughStaging COMMAND test_ops --gtest_filter=Formats/GemmWeights.*)
set_tests_properties(GemmWeightsStaged.EveryFormatThroughStaging PROPERTIES
  ENVIRONMENT "VGGT_EDGE_VALIDATE=1;VGGT_EDGE_FORCE_STAGING=1")

# --- evaluation issue tests ---
# The attention kernel's non-default tiles: an odd number of query rows per workgroup and key
# blocks longer than the hand-unrolled 32 steps (the looped path real GPUs with 32+ lanes take).
add_test(NAME AttentionTiles.OddRowsAndLongKeyBlocks COMMAND test_ops --gtest_filter=Shapes/AttentionT.*)
set_tests_properties(AttentionTiles.OddRowsAndLongKeyBlocks PROPERTIES
  ENVIRONMENT "VGGT_EDGE_VALIDATE=1;VGGT_EDGE_ATTN_ROWS=3;VGGT_EDGE_ATTN_KEYS=8")

vge_add_test(test_eval_io io/test_pose_conventions.cpp io/test_trajectory_io.cpp io/test_trajectory_association.cpp
             io/test_dataset.cpp io/test_colmap.cpp io/test_colmap_binary.cpp io/test_ply.cpp io/test_depth_export.cpp
             io/test_color_preview.cpp io/test_output_rule.cpp)
find_package(ZLIB REQUIRED)  # test_depth_export checks the PNG chunk CRC with zlib's crc32
target_link_libraries(test_eval_io PRIVATE vge_io ZLIB::ZLIB)
vge_add_test(test_eval eval/test_umeyama.cpp eval/test_ate_vs_evo.cpp eval/test_rpe.cpp eval/test_pose_auc.cpp
             eval/test_pointcloud_metrics.cpp eval/test_coverage_sweep.cpp eval/test_plots.cpp eval/test_pose_pairs.cpp
             eval/test_sweep_scored.cpp)
target_link_libraries(test_eval PRIVATE vge_eval)
# The CLI end to end: evo's numbers, the exact copy, an error, the sweep.
set(vge_eval_data ${CMAKE_CURRENT_SOURCE_DIR}/data/eval)
add_test(NAME EvalCli.fr1_rgbdslam_se3_matches_evo
         COMMAND vggt-edge eval --gt ${vge_eval_data}/trajectories/freiburg1_xyz-groundtruth.txt
                 --est ${vge_eval_data}/trajectories/freiburg1_xyz-rgbdslam.txt --align se3 --max-dt 0.01)
set_tests_properties(EvalCli.fr1_rgbdslam_se3_matches_evo PROPERTIES
                     PASS_REGULAR_EXPRESSION "paired: +785 poses.*ATE \\(translation\\) +rmse 0\\.013470 ")
add_test(NAME EvalCli.exact_sim3_copy_is_zero
         COMMAND vggt-edge eval --gt ${vge_eval_data}/peer_checks/vamr_checkerboard_s4/groundtruth_at_frames.txt
                 --est ${vge_eval_data}/peer_checks/vamr_checkerboard_s4/est_sim3_exact.txt --json)
set_tests_properties(EvalCli.exact_sim3_copy_is_zero PROPERTIES
                     PASS_REGULAR_EXPRESSION "\"ate\": {[^}]*\"rmse\": [0-9.]+e-(09|1[0-9])")
add_test(NAME EvalCli.malformed_line_names_file_and_line
         COMMAND vggt-edge eval --gt ${vge_eval_data}/tum_fr3_office_sg17/rgb.txt
                 --est ${vge_eval_data}/peer_checks/tum_fr3_office_sg17/est_se3_noise.txt)
set_tests_properties(EvalCli.malformed_line_names_file_and_line PROPERTIES
                     PASS_REGULAR_EXPRESSION "error: .*tum_fr3_office_sg17/rgb.txt:4: expected 8 numbers")
add_test(NAME EvalCli.sweep_writes_table_csv_and_plots
         COMMAND vggt-edge sweep ${vge_eval_data}/strecha_castle_p30 --strategies uniform,random --sizes 5,10,31
                 --seeds 3 --overwrite --out ${CMAKE_CURRENT_BINARY_DIR}/eval_sweep_castle)
set_tests_properties(EvalCli.sweep_writes_table_csv_and_plots PROPERTIES
                     PASS_REGULAR_EXPRESSION "size 31 skipped.*random +10 .*wrote .*results.csv")
# `sweep --weights`: VGGT's ATE per subset, the tiny fixture model on the shipped TUM sample.
vge_add_test(test_sweep_cli eval/test_sweep_weights_cli.cpp)
target_link_libraries(test_sweep_cli PRIVATE vge_pipeline)
add_dependencies(test_sweep_cli vggt-edge)
target_compile_definitions(test_sweep_cli PRIVATE VGE_CLI="$<TARGET_FILE:vggt-edge>"
                           VGE_DEMO_DATA="${PROJECT_SOURCE_DIR}/data/demo/tum_fr3_office_sg17")
# --- selection issue tests ---
vge_add_test(test_dino_embedder select/test_dino_embedder.cpp)
target_link_libraries(test_dino_embedder PRIVATE vge_select)
vge_add_test(test_select select/test_sampling.cpp select/test_kmeans.cpp select/test_kcenter.cpp
             select/test_online_kcenter.cpp select/test_embeddings_file.cpp select/test_weightfree_embedder.cpp
             select/test_frames.cpp select/test_select.cpp select/test_sequence_path.cpp
             select/test_selection_targets.cpp)
target_link_libraries(test_select PRIVATE vge_select vge_eval)
# --- model issue tests ---
vge_add_test(test_preprocess io/test_preprocess.cpp io/test_image_transform.cpp)
target_link_libraries(test_preprocess PRIVATE vge_io)
vge_add_test(test_model_forward model/test_forward_tiny_a.cpp model/test_geometry.cpp model/test_residency.cpp
             model/test_track_head_tiny_a.cpp model/test_block_real_width.cpp model/test_memory_only_1b.cpp
             model/test_forward_real_grid.cpp)
vge_add_test(test_infer_cli model/test_infer_cli.cpp model/test_infer_track_cli.cpp)
target_link_libraries(test_infer_cli PRIVATE vge_io)
target_compile_definitions(test_infer_cli PRIVATE VGE_EDGE_BINARY="$<TARGET_FILE:vggt-edge>")
add_dependencies(test_infer_cli vggt-edge)
target_link_libraries(test_model_forward PRIVATE vge_model vge_ops_ref)
vge_add_test(test_safetensors io/test_safetensors.cpp io/test_safetensors_writer.cpp io/test_safetensors_dtype.cpp
             io/test_safetensors_fixture.cpp)
target_link_libraries(test_safetensors PRIVATE vge_io)
vge_add_test(test_model_io model/test_config.cpp model/test_checkpoint_spec.cpp model/test_checkpoint_validate.cpp
             model/test_random_checkpoint.cpp)
target_link_libraries(test_model_io PRIVATE vge_model_io)
# test_random_checkpoint runs the tool as a program.
add_dependencies(test_model_io make_random_checkpoint)
target_compile_definitions(test_model_io PRIVATE VGE_RANDOM_CHECKPOINT_TOOL="$<TARGET_FILE:make_random_checkpoint>")
# --- profiler issue tests ---
vge_add_test(test_profile profile/trace_format.cpp profile/test_op_stats.cpp profile/test_trace_events.cpp
             profile/test_roofline.cpp profile/test_profile_tiny.cpp profile/test_profile_cli.cpp)
target_link_libraries(test_profile PRIVATE vge_profile)
# test_profile_cli runs the program itself.
add_dependencies(test_profile vggt-edge)
target_compile_definitions(test_profile PRIVATE VGE_CLI="$<TARGET_FILE:vggt-edge>")
# The human-readable output end to end on the tiny fixture, validation on and silent.
set(vge_tiny_a ${CMAKE_CURRENT_SOURCE_DIR}/data/golden/tiny-a)
add_test(NAME ProfileCli.tiny_fixture_prints_roof_table_and_trace
         COMMAND vggt-edge profile --weights ${vge_tiny_a}/weights.safetensors --config ${vge_tiny_a}/config.json
                 --frames 2 --roof-ms 5 --overwrite --trace ${CMAKE_CURRENT_BINARY_DIR}/profile_tiny_a_trace.json)
set_tests_properties(ProfileCli.tiny_fixture_prints_roof_table_and_trace PROPERTIES
                     ENVIRONMENT "VGGT_EDGE_VALIDATE=1"
                     PASS_REGULAR_EXPRESSION "roof: [0-9.]+ GFLOP/s .*timing check: .*by op and shape .*  linear .*trace: .*profile_tiny_a_trace.json"
                     FAIL_REGULAR_EXPRESSION "vulkan validation")
# --- main job issue tests ---: reconstruct and demo (pipeline library in process, and the program)
vge_add_test(test_reconstruct cli/test_reconstruct_units.cpp cli/test_reconstruct_pipeline.cpp
             cli/test_reconstruct_bad_input.cpp cli/test_reconstruct_cli.cpp cli/test_reconstruct_depth.cpp
             cli/test_warmup_cli.cpp)
target_link_libraries(test_reconstruct PRIVATE vge_pipeline ZLIB::ZLIB)
add_dependencies(test_reconstruct vggt-edge)
target_compile_definitions(test_reconstruct PRIVATE VGE_CLI="$<TARGET_FILE:vggt-edge>"
                           VGE_DEMO_DATA="${PROJECT_SOURCE_DIR}/data/demo/tum_fr3_office_sg17")
# COLMAP export: observations on a scene of known geometry (host only), and COLMAP's own
# model_analyzer and bundle_adjuster on it and on a reconstruction (skipped without colmap).
vge_add_test(test_colmap_export cli/test_colmap_export.cpp cli/test_colmap_tool.cpp)
target_link_libraries(test_colmap_export PRIVATE vge_pipeline)
add_dependencies(test_colmap_export vggt-edge)
target_compile_definitions(test_colmap_export PRIVATE VGE_CLI="$<TARGET_FILE:vggt-edge>"
                           VGE_DEMO_DATA="${PROJECT_SOURCE_DIR}/data/demo/tum_fr3_office_sg17")
# Nothing lost, nothing crashes: every command's output rule, exit codes, and signals sent
# to real child processes.
vge_add_test(test_cli_safety cli/test_output_safety.cpp cli/test_exit_codes.cpp cli/test_interrupt.cpp
             cli/test_info_cli.cpp)
target_link_libraries(test_cli_safety PRIVATE vge_pipeline)
add_dependencies(test_cli_safety vggt-edge make_random_checkpoint)
target_compile_definitions(test_cli_safety PRIVATE VGE_CLI="$<TARGET_FILE:vggt-edge>"
                           VGE_RANDOM_CHECKPOINT="$<TARGET_FILE:make_random_checkpoint>"
                           VGE_DEMO_DATA="${PROJECT_SOURCE_DIR}/data/demo/tum_fr3_office_sg17")
# --- quantization issue tests ---
vge_add_test(test_quant quant/test_weight_quant.cpp quant/test_quantize_file.cpp quant/test_quantized_model.cpp)
target_link_libraries(test_quant PRIVATE vge_quant vge_model vge_ops vge_pipeline)  # vge_pipeline: the sensitivity pass
# Host-only (no device, no fixture): malformed metadata of quantised files (tools/fuzz.sh's findings).
vge_add_test(test_quant_file quant/test_quantized_file_metadata.cpp quant/test_auto_scheme.cpp)
target_link_libraries(test_quant_file PRIVATE vge_quant)
# --- viewer issue tests ---: `view` and `reconstruct --view` (the program), the page in Chromium
vge_add_test(test_view view/test_view_units.cpp view/test_view_cli.cpp view/test_view_browser.cpp)
target_link_libraries(test_view PRIVATE vge_view vge_pipeline)
add_dependencies(test_view vggt-edge)
target_compile_definitions(test_view PRIVATE VGE_CLI="$<TARGET_FILE:vggt-edge>"
                           VGE_DEMO_DATA="${PROJECT_SOURCE_DIR}/data/demo/tum_fr3_office_sg17")
