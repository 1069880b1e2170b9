# Layer 3: the rig once (issue "Calibration"): board/ (camera intrinsics, the table from a board),
# spheres/ (finding and fitting the spheres), mirror/ (a mirror sphere from its reflection),
# radiometry/ (response, black level), rig.json; internal/ holds what is not the interface.
pif_add_library(pif_calibration
  SRCS
    board/board.cc
    board/table_plane.cc
    image_io.cc
    internal/limb_edge.cc
    internal/mirror_residuals.cc
    internal/mirror_rim.cc
    internal/silhouette_arcs.cc
    mirror/mirror_reflection.cc
    radiometry/radiometry.cc
    rig.cc
    spheres/robust_outline.cc
    spheres/sphere_calibration.cc
    spheres/sphere_detect.cc
    spheres/sphere_fit.cc
  DEPS pif_geometry pif_core pif_io Ceres::ceres ${PIF_OPENCV_LIBS} nlohmann_json::nlohmann_json)
