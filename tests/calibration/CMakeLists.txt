add_library(pif_calibration_testing STATIC analytic_images.cc)
target_link_libraries(pif_calibration_testing PUBLIC pif_calibration)
target_include_directories(pif_calibration_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

pif_add_test(calibration camera SRCS camera_test.cc DEPS pif_calibration_testing)
pif_add_test(calibration sphere_geometry SRCS sphere_geometry_test.cc DEPS pif_calibration)
pif_add_test(calibration sphere_residuals SRCS sphere_residuals_test.cc DEPS pif_calibration)
pif_add_test(calibration sphere_calibration SRCS sphere_calibration_test.cc
  DEPS pif_calibration_testing)
pif_add_test(calibration table_plane SRCS table_plane_test.cc DEPS pif_calibration)
pif_add_test(calibration robust_outline SRCS robust_outline_test.cc DEPS pif_calibration)
pif_add_test(calibration silhouette_arcs SRCS silhouette_arcs_test.cc
  DEPS pif_calibration_testing)
pif_add_test(calibration sphere_detect SRCS sphere_detect_test.cc DEPS pif_calibration_testing)
pif_add_test(calibration mirror_rim SRCS mirror_rim_test.cc DEPS pif_calibration)
pif_add_test(calibration mirror_reflection SRCS mirror_reflection_test.cc DEPS pif_calibration pif_synth)
pif_add_test(calibration board SRCS board_test.cc DEPS pif_calibration_testing)
pif_add_test(calibration rig SRCS rig_test.cc DEPS pif_calibration_testing)
pif_add_test(calibration radiometry SRCS radiometry_test.cc DEPS pif_calibration_testing)
pif_add_test(calibration limb_edge SRCS limb_edge_test.cc DEPS pif_calibration)
pif_add_test(calibration hard_light_paths SRCS hard_light_paths_test.cc DEPS pif_calibration pif_synth)
pif_add_test(calibration charuco SRCS charuco_test.cc DEPS pif_calibration pif_synth)
pif_add_test(calibration sphere_covariance SRCS sphere_covariance_test.cc
  DEPS pif_calibration_testing)
