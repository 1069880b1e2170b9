# Layer 5: frame sources (V4L2, libcamera, files, synthetic), capture session, journal, coverage;
# the chain's stages: frames to linear radiance, the light log, the near-light build; the tracking
# of a folder of photographs.
pif_add_library(pif_capture
  SRCS
    chain_build.cc
    chain_calibrate.cc
    dataset_geometry.cc
    dataset_relight.cc
    capture_session.cc
    chain_track.cc
    session_folder.cc
    spot_aim.cc
    frame_radiometry.cc
    frame_sources.cc
    image_circle_detect.cc
    light_log.cc
    coverage.cc
    coverage_plot.cc
    near_light_normalise.cc
    near_light_sh.cc
    near_light_sh_orders.cc
    photo_tracking.cc
    plugin.cc
    v4l2_io.cc
    v4l2_source.cc
  DEPS pif_tracker pif_calibration pif_dataset pif_io pif_core ${PIF_OPENCV_LIBS} ${CMAKE_DL_LIBS})
# The optional libcamera source: options and pixel unpacking always, the device part with libcamera.
target_sources(pif_capture PRIVATE libcamera_common.cc)
if(LIBCAMERA_FOUND)
  target_sources(pif_capture PRIVATE libcamera_source.cc)
  target_link_libraries(pif_capture PRIVATE PkgConfig::LIBCAMERA)
else()
  target_sources(pif_capture PRIVATE libcamera_source_stub.cc)
endif()
# Plugins sit beside the pif binary; the build tree is the fallback for the tests' executables.
set_source_files_properties(plugin.cc PROPERTIES
  COMPILE_DEFINITIONS PIF_PLUGIN_DIR="${CMAKE_BINARY_DIR}")
# pif_video.so: video files through OpenCV videoio (FFmpeg, GStreamer), loaded when one is opened.
add_library(pif_video MODULE plugins/video_plugin.cc)
target_include_directories(pif_video PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(pif_video PRIVATE opencv_core opencv_videoio)
set_target_properties(pif_video PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
add_dependencies(pif_capture pif_video)
