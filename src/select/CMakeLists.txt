# select: frame-subset selection (embeddings, uniform/random/k-means/k-center, online).
# Depends on ops (the k-center distances run on the GPU) and io (frame sources, files).
add_library(vge_select STATIC
  embeddings.cpp
  embeddings_file.cpp
  embedder.cpp
  dino_embedder.cpp
  weightfree_embedder.cpp
  embed_frames.cpp
  sampling.cpp
  kmeans.cpp
  kcenter.cpp
  online_kcenter.cpp
  sequence_path.cpp
  select.cpp
  contact_sheet.cpp)
target_include_directories(vge_select PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(vge_select PUBLIC vge_ops vge_io vge_model Eigen3::Eigen)  # vge_model: DINOv2 embeddings
