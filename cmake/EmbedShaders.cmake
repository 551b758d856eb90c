# Compile GLSL compute shaders to SPIR-V at build time and embed the words in a
# C++ source: no shader file is looked up at run time. Any glslc warning fails
# the build (-Werror). Variants of one .comp come from -D defines, never copies.
#
#   vggt_edge_shader(<name> <file.comp> [COOPMAT] [DEFINES A=1 B ...])
#   vggt_edge_embed_shaders(<library-target>)   # after all vggt_edge_shader calls
#
# COOPMAT shaders use GL_KHR_cooperative_matrix, which Debian 12's glslc (glslang 11/12) cannot
# compile. Where the configured glslc can, they are compiled like the rest and the target
# vge_update_prebuilt_shaders refreshes shaders/prebuilt/; elsewhere the build embeds
# shaders/prebuilt/<name>.spv.inc, whose first line records a hash of the sources, defines and
# flags it was compiled from: configure stops if the sources have changed since
# (`./tools/dev prebuild-shaders` recompiles them with a newer glslang).

set(VGGT_EDGE_SHADER_ENV "vulkan1.1" CACHE STRING "glslc --target-env")
set(VGGT_EDGE_PREBUILT_DIR "${PROJECT_SOURCE_DIR}/shaders/prebuilt")

# The compiler flags of every shader (also hashed into prebuilt shaders: a change of them makes
# the prebuilt SPIR-V stale). -I: includes are relative to shaders/.
set(VGGT_EDGE_GLSLC_FLAGS --target-env=${VGGT_EDGE_SHADER_ENV} -fshader-stage=compute -Werror -O)

# Does ${GLSLC} compile our cooperative-matrix shader? (The probe is the shader itself: a glslang
# that knows the extension but not everything the shader uses must fall back, not fail.)
if(NOT DEFINED CACHE{VGGT_EDGE_GLSLC_COOPMAT})
  execute_process(COMMAND ${GLSLC} ${VGGT_EDGE_GLSLC_FLAGS} -I "${PROJECT_SOURCE_DIR}/shaders" -DWFMT_F16 -DYFMT_F16
                          -o "${CMAKE_BINARY_DIR}/glslc_coopmat_probe.spv" "${PROJECT_SOURCE_DIR}/shaders/gemm_coopmat.comp"
                  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
  if(rc EQUAL 0)
    set(VGGT_EDGE_GLSLC_COOPMAT ON CACHE BOOL "glslc compiles shaders/gemm_coopmat.comp (else shaders/prebuilt/)")
  else()
    set(VGGT_EDGE_GLSLC_COOPMAT OFF CACHE BOOL "glslc compiles shaders/gemm_coopmat.comp (else shaders/prebuilt/)")
  endif()
  message(STATUS "glslc compiles GL_KHR_cooperative_matrix: ${VGGT_EDGE_GLSLC_COOPMAT} (OFF: shaders/prebuilt/ is embedded)")
endif()

# The files a shader is built from: the source and, recursively, its #include "..." files.
function(vggt_edge_shader_sources source out_var)
  set(files "${source}")
  set(todo "${source}")
  while(todo)
    list(POP_FRONT todo f)
    file(STRINGS "${f}" lines REGEX "^#include \"[^\"]+\"")
    get_filename_component(dir "${f}" DIRECTORY)
    foreach(l IN LISTS lines)
      string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" inc "${l}")
      # As glslc: next to the including file first, then the -I directory (shaders/).
      set(path "${dir}/${inc}")
      if(NOT EXISTS "${path}")
        set(path "${CMAKE_CURRENT_SOURCE_DIR}/${inc}")
      endif()
      if(NOT path IN_LIST files)
        list(APPEND files "${path}")
        list(APPEND todo "${path}")
      endif()
    endforeach()
  endwhile()
  set(${out_var} "${files}" PARENT_SCOPE)
endfunction()

# What a prebuilt shader was compiled from: sources (relative to the project), defines, flags.
function(vggt_edge_shader_hash source defs out_var)
  vggt_edge_shader_sources("${source}" files)
  string(JOIN " " flags ${VGGT_EDGE_GLSLC_FLAGS} ${defs})
  set(text "glslc ${flags}\n")
  foreach(f IN LISTS files)
    file(SHA256 "${f}" h)
    file(RELATIVE_PATH rel "${PROJECT_SOURCE_DIR}" "${f}")
    string(APPEND text "${rel} ${h}\n")
  endforeach()
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${files})
  string(SHA256 h "${text}")
  set(${out_var} "${h}" PARENT_SCOPE)
endfunction()

function(vggt_edge_shader name source)
  cmake_parse_arguments(ARG "COOPMAT" "" "DEFINES" ${ARGN})
  set(src "${CMAKE_CURRENT_SOURCE_DIR}/${source}")
  set(out "${CMAKE_CURRENT_BINARY_DIR}/spv/${name}.spv.inc")
  set(defs "")
  foreach(d IN LISTS ARG_DEFINES)
    list(APPEND defs "-D${d}")
  endforeach()
  if(ARG_COOPMAT)
    vggt_edge_shader_hash("${src}" "${defs}" hash)
    set(prebuilt "${VGGT_EDGE_PREBUILT_DIR}/${name}.spv.inc")
    if(NOT VGGT_EDGE_GLSLC_COOPMAT)
      if(NOT EXISTS "${prebuilt}")
        message(FATAL_ERROR "${prebuilt} is missing and ${GLSLC} cannot compile GL_KHR_cooperative_matrix: "
                            "run ./tools/dev prebuild-shaders")
      endif()
      file(STRINGS "${prebuilt}" first LIMIT_COUNT 1)
      if(NOT first STREQUAL "// source-hash: ${hash}")
        message(FATAL_ERROR "${prebuilt} was compiled from other sources than ${source} and its includes have now "
                            "(${GLSLC} cannot compile GL_KHR_cooperative_matrix to refresh it): run ./tools/dev prebuild-shaders")
      endif()
      configure_file("${prebuilt}" "${out}" COPYONLY)
      set_property(GLOBAL APPEND PROPERTY VGGT_EDGE_SHADER_NAMES "${name}")
      set_property(GLOBAL APPEND PROPERTY VGGT_EDGE_SHADER_OUTPUTS "${out}")
      return()
    endif()
    set_property(GLOBAL APPEND PROPERTY VGGT_EDGE_PREBUILT_COMMANDS
                 "COMMAND;${CMAKE_COMMAND};-Din=${out};-Dout=${prebuilt};-Dhash=${hash};-P;${PROJECT_SOURCE_DIR}/cmake/WritePrebuiltShader.cmake")
    set_property(GLOBAL APPEND PROPERTY VGGT_EDGE_PREBUILT_DEPENDS "${out}")
  endif()
  add_custom_command(
    OUTPUT "${out}"
    COMMAND ${CMAKE_COMMAND} -E make_directory "${CMAKE_CURRENT_BINARY_DIR}/spv"
    COMMAND ${GLSLC} ${VGGT_EDGE_GLSLC_FLAGS} -I "${CMAKE_CURRENT_SOURCE_DIR}" ${defs}
            -MD -MF "${out}.d" -mfmt=c -o "${out}" "${src}"
    DEPENDS "${src}"
    DEPFILE "${out}.d"
    COMMENT "glslc ${name}"
    VERBATIM)
  set_property(GLOBAL APPEND PROPERTY VGGT_EDGE_SHADER_NAMES "${name}")
  set_property(GLOBAL APPEND PROPERTY VGGT_EDGE_SHADER_OUTPUTS "${out}")
endfunction()

function(vggt_edge_embed_shaders target)
  get_property(prebuilt_cmds GLOBAL PROPERTY VGGT_EDGE_PREBUILT_COMMANDS)
  get_property(prebuilt_deps GLOBAL PROPERTY VGGT_EDGE_PREBUILT_DEPENDS)
  if(prebuilt_deps)
    add_custom_target(vge_update_prebuilt_shaders ${prebuilt_cmds} DEPENDS ${prebuilt_deps}
                      COMMENT "refreshing shaders/prebuilt/" VERBATIM)
  endif()
  get_property(names GLOBAL PROPERTY VGGT_EDGE_SHADER_NAMES)
  get_property(outputs GLOBAL PROPERTY VGGT_EDGE_SHADER_OUTPUTS)
  set(gen "${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp")
  find_package(ZLIB REQUIRED)
  target_link_libraries(${target} PRIVATE ZLIB::ZLIB)
  if(NOT CMAKE_CROSSCOMPILING)
    # One zlib stream for all variants (shaders/pack_spirv.cpp, a tool of this build).
    add_executable(vge_pack_spirv "${PROJECT_SOURCE_DIR}/shaders/pack_spirv.cpp")
    target_link_libraries(vge_pack_spirv PRIVATE ZLIB::ZLIB)
    set(list_text "")
    foreach(n o IN ZIP_LISTS names outputs)
      string(APPEND list_text "${n} ${o}\n")
    endforeach()
    set(list "${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.list")
    file(GENERATE OUTPUT "${list}" CONTENT "${list_text}")
    add_custom_command(OUTPUT "${gen}" COMMAND vge_pack_spirv "${gen}" "${list}"
                       DEPENDS vge_pack_spirv ${outputs} "${list}" COMMENT "packing ${CMAKE_CURRENT_BINARY_DIR}/spv" VERBATIM)
    target_sources(${target} PRIVATE "${gen}")
    target_include_directories(${target} PRIVATE "${CMAKE_CURRENT_BINARY_DIR}")
    return()
  endif()
  # Cross-compiling: the build's tools cannot run here, so the words are embedded as they are.
  set(body "// Generated by cmake/EmbedShaders.cmake: do not edit.\n")
  string(APPEND body "#include \"runtime/shader_registry.h\"\n\n")
  string(APPEND body "namespace vge::shaders {\nnamespace {\n")
  foreach(n IN LISTS names)
    string(APPEND body "const uint32_t k_${n}[] =\n#include \"spv/${n}.spv.inc\"\n;\n")
  endforeach()
  string(APPEND body "}  // namespace\n\nstd::span<const EmbeddedShader> all() {\n  static const EmbeddedShader table[] = {\n")
  foreach(n IN LISTS names)
    string(APPEND body "      {\"${n}\", std::span<const uint32_t>(k_${n})},\n")
  endforeach()
  string(APPEND body "  };\n  return table;\n}\n}  // namespace vge::shaders\n")
  file(GENERATE OUTPUT "${gen}" CONTENT "${body}")
  target_sources(${target} PRIVATE "${gen}" ${outputs})
  target_include_directories(${target} PRIVATE "${CMAKE_CURRENT_BINARY_DIR}")
endfunction()
