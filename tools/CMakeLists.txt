# tools: developer programs (random checkpoints, ...) land here with their issues.

# Random VGGT checkpoint with the official names and shapes (benchmarks, memory tests):
# build/tools/make_random_checkpoint. Host-only: needs no Vulkan device.
add_executable(make_random_checkpoint make_random_checkpoint.cpp ${PROJECT_SOURCE_DIR}/src/cli/stop_signals.cpp)
target_include_directories(make_random_checkpoint PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(make_random_checkpoint PRIVATE vge_model_io CLI11::CLI11)
