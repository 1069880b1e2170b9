# Layer 7: the pif command, a thin main over a command library that tests call in-process.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  OUTPUT_VARIABLE PIF_GIT_HASH OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT PIF_GIT_HASH)
  set(PIF_GIT_HASH "unknown")
endif()

pif_add_library(pif_commands
  SRCS
    dispatch.cc
    commands.cc
    bench_calibration.cc
    bench_relight.cc
    bench_render.cc
    cmd_calibrate.cc
    cmd_calibrate_camera.cc
    cmd_calibrate_response.cc
    cmd_calibrate_spheres.cc
    calibrate_parts.cc
    bench_tracker.cc
    cmd_track.cc
    cmd_capture.cc
    capture_view.cc
    track_review.cc
    cmd_bench.cc
    cmd_render.cc
    bench_codec.cc
    cmd_codec.cc
    cmd_info.cc
    cmd_coverage.cc
    codec_bench_scene.cc
    cmd_build.cc
    cmd_relight.cc
    cmd_export.cc cmd_import.cc
    cmd_view.cc
    bench_rti.cc
    bench_adaptive.cc
    bench_all.cc
    report_plot.cc
    stability_cases.cc
    build_options.cc
    cmd_run.cc
    cmd_version.cc
    options.cc
    pipeline.cc
    pipeline_eval.cc
    bench_pipeline.cc
    bench_capture.cc
    pipeline_showcase.cc
    run_report.cc
  DEPS pif_eval pif_core pif_io pif_dataset pif_synth pif_calibration pif_tracker pif_capture pif_viewer
    CLI11::CLI11 nlohmann_json::nlohmann_json Ceres::ceres ${PIF_OPENCV_LIBS} OpenEXR::OpenEXR zstd::libzstd_shared)
# Only the version command sees the hash: a new commit then recompiles one file, not the library
# (a target-wide definition also invalidates the precompiled header).
set_source_files_properties(cmd_version.cc PROPERTIES COMPILE_DEFINITIONS
  "PIF_VERSION=\"${PROJECT_VERSION}\";PIF_GIT_HASH=\"${PIF_GIT_HASH}\"")
# nlohmann/json and Eigen are parsed once for the ~30 command files, not once each: measured on
# cmd_info.cc at -O3, 23.6 s without the precompiled header, 17.2 s with it.
target_precompile_headers(pif_commands PRIVATE
  <nlohmann/json.hpp> <Eigen/Core> <map> <string> <vector> <functional> <memory>)
if(LIBCAMERA_FOUND)
  target_compile_definitions(pif_commands PRIVATE PIF_LIBCAMERA_VERSION="${LIBCAMERA_VERSION}")
endif()

# pif_view.so: the live window of pif capture through OpenCV highgui (Qt), loaded when opened.
add_library(pif_view MODULE plugins/view_plugin.cc)
target_include_directories(pif_view PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(pif_view PRIVATE opencv_core opencv_highgui)
set_target_properties(pif_view PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
add_dependencies(pif_commands pif_view)

add_executable(pif main.cc)
target_link_libraries(pif PRIVATE pif_commands)
# The CLI lives at build/pif, whatever the generator.
set_target_properties(pif PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
