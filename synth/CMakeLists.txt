# The synthetic camera: a ray-traced tabletop rig with known ground truth (issue "The synthetic camera").
pif_add_library(pif_synth
  SRCS
    board.cc
    geometry.cc
    light_path.cc
    live_person.cc
    renderer.cc
    scene.cc
    scene_json.cc
    output.cc
    sensor.cc
    synthetic_source.cc
    truth.cc
  DEPS pif_geometry pif_core pif_io nlohmann_json::nlohmann_json ${PIF_OPENCV_LIBS} OpenEXR::OpenEXR Threads::Threads)
