# io: host-only readers and writers (images, frame sources, safetensors, datasets,
# PLY / COLMAP / TUM / depth exports). No Vulkan here.
add_library(vge_io STATIC
  atomic_file.cpp
  output_rule.cpp
  staged_output_dir.cpp
  tum_list.cpp
  # --- datasets, trajectories and exports (evaluation issue) ---
  pose_conventions.cpp
  dataset_text_lines.cpp
  trajectory.cpp
  trajectory_association.cpp
  dataset.cpp
  colmap_read.cpp
  colmap_write.cpp
  colmap_binary.cpp
  colmap_camera_models.cpp
  ply_write.cpp
  ply_read.cpp
  depth_export_png.cpp
  depth_export_pfm.cpp
  png_text.cpp
  color_preview.cpp
  # --- frame sources: folders, videos, lists (selection issue) ---
  frames.cpp
  # --- safetensors and checkpoints (model issue) ---
  pil_resize.cpp
  preprocess.cpp
  safetensors.cpp
  safetensors_writer.cpp
)
target_include_directories(vge_io PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(vge_io PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json ${OpenCV_LIBS})
target_include_directories(vge_io SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
