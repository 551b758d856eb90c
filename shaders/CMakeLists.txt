# Every compute shader variant, compiled by glslc at build time and embedded in
# vge_shaders (see cmake/EmbedShaders.cmake). Name = what ops ask the registry for.
vggt_edge_shader(elementwise elementwise.comp)
vggt_edge_shader(layernorm layernorm.comp)
vggt_edge_shader(softmax softmax.comp)
vggt_edge_shader(gemm_f32 gemm.comp)
vggt_edge_shader(gemm_f32_vec4 gemm.comp DEFINES VEC4)
vggt_edge_shader(kcenter_distance_f32 kcenter_distance.comp)
vggt_edge_shader(kcenter_distance_f32_vec4 kcenter_distance.comp DEFINES VEC4)
vggt_edge_shader(attention attention.comp)
vggt_edge_shader(qk_norm_rope qk_norm_rope.comp)
vggt_edge_shader(patch_im2col patch_im2col.comp)
vggt_edge_shader(assemble_tokens assemble_tokens.comp)
vggt_edge_shader(copy_rows copy_rows.comp)
vggt_edge_shader(adaln_modulate adaln_modulate.comp)

add_library(vge_shaders STATIC)
vggt_edge_embed_shaders(vge_shaders)
target_include_directories(vge_shaders PRIVATE ${PROJECT_SOURCE_DIR}/src)
