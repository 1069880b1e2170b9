# Layer 3: camera intrinsics, spheres, table plane, radiometry (issue "Calibration").
pif_add_library(pif_calibration
  SRCS
    board.cc
    image_io.cc
    limb_edge.cc
    mirror_rim.cc
    mirror_reflection.cc
    mirror_residuals.cc
    radiometry.cc
    rig.cc
    robust_outline.cc
    silhouette_arcs.cc
    sphere_calibration.cc
    sphere_detect.cc
    sphere_fit.cc
    table_plane.cc
  DEPS pif_geometry pif_core pif_io Ceres::ceres ${PIF_OPENCV_LIBS} nlohmann_json::nlohmann_json)
