# view: `vggt-edge view` -- a reconstruction folder as one self-contained HTML page (the
# viewer and three.js inlined). Host-only: reads the folder through io, no Vulkan.
add_library(vge_view STATIC
  view_scene.cpp   # what the folder holds: points, cameras, trajectory, aligned ground truth
  page_points.cpp  # which points go in the page and how they are packed
  base64.cpp
  thumbnails.cpp
  view_page.cpp    # the page: template + viewer + three.js + the scene as JSON
)
target_include_directories(vge_view PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(vge_view PUBLIC vge_io)
include(${PROJECT_SOURCE_DIR}/cmake/EmbedTextFiles.cmake)
set(three ${PROJECT_SOURCE_DIR}/third_party/three)
vge_embed_text_files(vge_view NAMESPACE vge::view::assets HEADER view/view_assets.h FILES
  page_template=assets/view.html
  viewer_js=assets/viewer.js
  three_core=${three}/three.core.min.js
  three_module=${three}/three.module.min.js
  orbit_controls=${three}/OrbitControls.js)
