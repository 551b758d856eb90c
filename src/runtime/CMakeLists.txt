# runtime: Vulkan instance, device choice and capabilities, memory, pipelines,
# the dispatch recorder with timestamps. Depends on nothing else of ours.
add_library(vge_runtime STATIC
  vk_check.cpp
  instance.cpp
  llvmpipe_width.cpp
  device_caps.cpp
  device_profile.cpp
  device_select.cpp
  context.cpp
  kernel_options.cpp
  memory.cpp
  recorder.cpp
  submit.cpp
  tensor.cpp
  shader_registry.cpp
  spirv_requirements.cpp)
target_include_directories(vge_runtime PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/include)
find_package(ZLIB REQUIRED)  # the embedded shaders are one zlib stream (runtime/shader_registry.h)
target_link_libraries(vge_runtime PUBLIC Vulkan::Vulkan nlohmann_json::nlohmann_json PRIVATE vge_shaders ZLIB::ZLIB)
