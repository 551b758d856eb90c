# Every compute shader variant, compiled by glslc at build time and embedded in
# vge_shaders (see cmake/EmbedShaders.cmake). Name = what ops ask the registry for: the op's
# name (src/ops/<op>.cpp), with a suffix per variant.
vggt_edge_shader(elementwise elementwise.comp)
vggt_edge_shader(elementwise_v4 elementwise.comp DEFINES VEC4)  # whole vec4s: a, b as texels
vggt_edge_shader(elementwise_v4_sr elementwise.comp DEFINES VEC4 STORAGE_READS)
vggt_edge_shader(layer_norm layer_norm.comp)
vggt_edge_shader(layer_norm_v4 layer_norm.comp DEFINES VEC4)  # C % 4 == 0: vec4s, x/weight/bias as texels
vggt_edge_shader(layer_norm_v4_sr layer_norm.comp DEFINES VEC4 STORAGE_READS)
vggt_edge_shader(softmax softmax.comp)
vggt_edge_shader(gemm_f32 gemm.comp)
vggt_edge_shader(gemm_f32_vec4 gemm.comp DEFINES VEC4)
vggt_edge_shader(gemm_row_sum gemm_row_sum.comp)  # Σk X per row for int8 weights
# _sr: read-only operands through storage buffers (STORAGE_READS, common/operand_reads.glsl), for
# devices whose texel buffers are too small; _sr_xf16: with an fp16 X (read as fp16 pairs in words).
vggt_edge_shader(gemm_row_sum_sr gemm_row_sum.comp DEFINES STORAGE_READS)
vggt_edge_shader(gemm_row_sum_sr_xf16 gemm_row_sum.comp DEFINES STORAGE_READS X_F16)
foreach(fmt f32 f16 int8 int4 int8g)  # int8g: int8 with per-group scales (WFMT_I8G)
  string(TOUPPER ${fmt} def)
  string(REPLACE "INT" "I" def ${def})
  vggt_edge_shader(gemm_rotate_${fmt} gemm_rotate.comp DEFINES WFMT_${def})
  vggt_edge_shader(gemm_rotate_${fmt}_packed gemm_rotate.comp DEFINES WFMT_${def} WPACKED)
  vggt_edge_shader(gemm_tiled_${fmt} gemm_tiled.comp DEFINES WFMT_${def})
  # fp16 storage of R and Y (_yf16); fp16 X needs no variant (an RGBA16F / R16F texel view)
  vggt_edge_shader(gemm_rotate_${fmt}_yf16 gemm_rotate.comp DEFINES WFMT_${def} YFMT_F16)
  vggt_edge_shader(gemm_rotate_${fmt}_packed_yf16 gemm_rotate.comp DEFINES WFMT_${def} WPACKED YFMT_F16)
  vggt_edge_shader(gemm_tiled_${fmt}_yf16 gemm_tiled.comp DEFINES WFMT_${def} YFMT_F16)
  foreach(x "" _xf16)  # storage reads (see gemm_row_sum_sr above), X fp32 or fp16
    set(xdef STORAGE_READS)
    if(x)
      list(APPEND xdef X_F16)
    endif()
    vggt_edge_shader(gemm_rotate_${fmt}_sr${x} gemm_rotate.comp DEFINES WFMT_${def} ${xdef})
    vggt_edge_shader(gemm_rotate_${fmt}_packed_sr${x} gemm_rotate.comp DEFINES WFMT_${def} WPACKED ${xdef})
    vggt_edge_shader(gemm_tiled_${fmt}_sr${x} gemm_tiled.comp DEFINES WFMT_${def} ${xdef})
    vggt_edge_shader(gemm_rotate_${fmt}_yf16_sr${x} gemm_rotate.comp DEFINES WFMT_${def} YFMT_F16 ${xdef})
    vggt_edge_shader(gemm_rotate_${fmt}_packed_yf16_sr${x} gemm_rotate.comp DEFINES WFMT_${def} WPACKED YFMT_F16 ${xdef})
    vggt_edge_shader(gemm_tiled_${fmt}_yf16_sr${x} gemm_tiled.comp DEFINES WFMT_${def} YFMT_F16 ${xdef})
  endforeach()
  # VK_KHR_cooperative_matrix (GPUs): from source with a glslc that knows it, else shaders/prebuilt/
  vggt_edge_shader(gemm_coopmat_${fmt} gemm_coopmat.comp COOPMAT DEFINES WFMT_${def})
  vggt_edge_shader(gemm_coopmat_${fmt}_yf16 gemm_coopmat.comp COOPMAT DEFINES WFMT_${def} YFMT_F16)
endforeach()
vggt_edge_shader(kcenter_f32 kcenter.comp)
vggt_edge_shader(kcenter_f32_vec4 kcenter.comp DEFINES VEC4)
vggt_edge_shader(kcenter_f32_sr kcenter.comp DEFINES STORAGE_READS)
vggt_edge_shader(kcenter_f32_vec4_sr kcenter.comp DEFINES VEC4 STORAGE_READS)
vggt_edge_shader(attention attention.comp)
vggt_edge_shader(attention_sr attention.comp DEFINES STORAGE_READS)
vggt_edge_shader(qk_norm_rope qk_norm_rope.comp)
vggt_edge_shader(qk_norm_rope_v4 qk_norm_rope.comp DEFINES VEC4)  # head_dim % 16 == 0
vggt_edge_shader(patch_im2col patch_im2col.comp)
vggt_edge_shader(assemble_tokens assemble_tokens.comp)
vggt_edge_shader(copy_rows copy_rows.comp)
vggt_edge_shader(copy_rows_v4 copy_rows.comp DEFINES VEC4)  # fp32, whole vec4s
vggt_edge_shader(copy_rows_f32_f16 copy_rows.comp DEFINES DST_F16)
vggt_edge_shader(copy_rows_f16_f32 copy_rows.comp DEFINES SRC_F16)
vggt_edge_shader(adaln_modulate adaln_modulate.comp)
vggt_edge_shader(conv2d conv2d.comp)  # its im2col; the GEMM does the rest
vggt_edge_shader(conv2d_sr conv2d.comp DEFINES STORAGE_READS)
vggt_edge_shader(conv2d_v4 conv2d.comp DEFINES VEC4)  # C % 4 == 0: vec4 segments
vggt_edge_shader(conv2d_v4_sr conv2d.comp DEFINES VEC4 STORAGE_READS)
vggt_edge_shader(conv_transpose2d conv_transpose2d.comp)  # its scatter after the GEMM
vggt_edge_shader(conv_transpose2d_v4 conv_transpose2d.comp DEFINES VEC4)  # OC % 4 == 0
vggt_edge_shader(resize_bilinear resize_bilinear.comp)
vggt_edge_shader(resize_bilinear_sr resize_bilinear.comp DEFINES STORAGE_READS)
vggt_edge_shader(resize_bilinear_v4 resize_bilinear.comp DEFINES VEC4)  # C % 4 == 0
vggt_edge_shader(resize_bilinear_v4_sr resize_bilinear.comp DEFINES VEC4 STORAGE_READS)
# --- track head --- CorrBlock pyramid, correlation lookup, query-feature sampling
vggt_edge_shader(avg_pool2x2_nhwc avg_pool2x2_nhwc.comp)
vggt_edge_shader(corr_sample corr_sample.comp)
vggt_edge_shader(sample_points_bilinear sample_points_bilinear.comp)
# --- profiler issue --- the roofline microbenchmarks of `vggt-edge profile`
vggt_edge_shader(roof_fma roof_fma.comp)
vggt_edge_shader(roof_bandwidth roof_bandwidth.comp)
vggt_edge_shader(roof_bandwidth_texel roof_bandwidth.comp DEFINES TEXEL)

add_library(vge_shaders STATIC)
vggt_edge_embed_shaders(vge_shaders)
target_include_directories(vge_shaders PRIVATE ${PROJECT_SOURCE_DIR}/src)
