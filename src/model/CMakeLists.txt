# model: VGGT, module by module as the official vggt/ package (config, weights, layers, heads).
#
# vge_model_io: host-only model description — the configuration (config.json of
# the golden fixtures, VGGT-1B defaults built in), the checkpoint layout it implies
# and the checkpoint check. No Vulkan: tools and tests use it without a device.
add_library(vge_model_io STATIC
  config.cpp
  config_json.cpp
  checkpoint_spec.cpp
  checkpoint_validate.cpp
  shapes_only_checkpoint.cpp)
target_include_directories(vge_model_io PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(vge_model_io PUBLIC vge_io vge_quant PRIVATE nlohmann_json::nlohmann_json)  # vge_quant: quantised checkpoints

# vge_model: the forward pass on the device, modules named as the official tree
# (layers/, aggregator, heads/, vggt). (Lead's section.)
add_library(vge_model STATIC
  weights.cpp
  residency.cpp
  capture.cpp
  layers/block.cpp
  layers/pos_embed.cpp
  layers/vision_transformer.cpp
  aggregator.cpp
  heads/head_act.cpp
  heads/camera_head.cpp
  heads/head_utils.cpp
  heads/dpt_head.cpp
  heads/track_head.cpp
  heads/track_modules/utils.cpp
  heads/track_modules/modules.cpp
  heads/track_modules/blocks.cpp
  heads/track_modules/base_track_predictor.cpp
  geometry.cpp
  vggt.cpp)
target_link_libraries(vge_model PUBLIC vge_model_io vge_ops vge_io vge_quant)  # vge_quant: quantised checkpoints
