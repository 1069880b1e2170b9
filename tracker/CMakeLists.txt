# Layer 4: highlight detection, light direction and position, Ceres refinement (issue "The tracker").
pif_add_library(pif_tracker
  SRCS
    highlight.cc
    highlight_cap.cc
    highlight_core.cc
    light_solver.cc
    near_light.cc
    room_mask.cc
    track_report.cc
    tracker.cc
    tracker_select.cc
    triangulate.cc
  DEPS pif_geometry pif_core pif_io Ceres::ceres nlohmann_json::nlohmann_json)
