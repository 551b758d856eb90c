# build-bundle/ only (tools/bundle/make_bundle.sh passes it as CMAKE_PROJECT_INCLUDE, with
# VGGT_EDGE_STATIC_OPENCV = the prefix of tools/bundle/opencv_min.sh): the programs are linked
# against that minimal static OpenCV instead of Debian's shared one, whose libraries need ~240
# others (GDAL, FFmpeg, GStreamer, ICU, ...).
#
# Compiling is left as it is, against Debian's headers: the static build is the same OpenCV
# version (4.6.0, Debian's own source package) with the same ABI, and keeping the compile commands
# of the regular build lets ccache reuse its objects (a bundle costs links, not a rebuild). Only the
# imported targets' files change, once the top-level CMakeLists.txt has found OpenCV.
if(NOT VGGT_EDGE_STATIC_OPENCV)
  message(FATAL_ERROR "static_opencv.cmake needs -DVGGT_EDGE_STATIC_OPENCV=<prefix of tools/bundle/opencv_min.sh>")
endif()

function(vge_link_static_opencv)
  if(NOT OpenCV_VERSION VERSION_EQUAL 4.6.0)
    message(FATAL_ERROR "the bundle's static OpenCV is 4.6.0; the headers found are ${OpenCV_VERSION}")
  endif()
  find_package(PNG REQUIRED)
  find_package(JPEG REQUIRED)
  find_package(ZLIB REQUIRED)
  # Each static archive before the ones it uses (the order the linker needs).
  set(deps_core "dl;pthread;rt;${ZLIB_LIBRARIES}")
  set(deps_imgproc "opencv_core")
  set(deps_imgcodecs "opencv_imgproc;opencv_core;${PNG_LIBRARIES};${JPEG_LIBRARIES};${ZLIB_LIBRARIES}")
  set(deps_videoio "opencv_imgcodecs;opencv_imgproc;opencv_core")
  foreach(m core imgproc imgcodecs videoio)
    set(archive "${VGGT_EDGE_STATIC_OPENCV}/lib/libopencv_${m}.a")
    if(NOT EXISTS "${archive}")  # checked here: a missing archive would otherwise surface as a link error
      message(FATAL_ERROR "${archive}: missing (run tools/bundle/opencv_min.sh)")
    endif()
    set_target_properties(opencv_${m} PROPERTIES
      IMPORTED_LOCATION_RELEASE "${archive}"
      IMPORTED_NO_SONAME_RELEASE TRUE
      IMPORTED_SONAME_RELEASE ""
      IMPORTED_LINK_DEPENDENT_LIBRARIES_RELEASE ""
      INTERFACE_LINK_LIBRARIES "${deps_${m}}")
  endforeach()
  message(STATUS "vggt-edge bundle: OpenCV linked statically from ${VGGT_EDGE_STATIC_OPENCV}")
endfunction()

cmake_language(DEFER DIRECTORY "${CMAKE_SOURCE_DIR}" CALL vge_link_static_opencv)

# OpenCV's objects are compiled one function per section: the linker drops what the programs never
# call (most of core and imgproc), which keeps the bundle inside its size limit.
add_link_options(LINKER:--gc-sections)
