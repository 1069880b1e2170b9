pif_add_test(geometry camera SRCS camera_test.cc DEPS pif_geometry pif_calibration_testing)
pif_add_test(geometry pinhole SRCS pinhole_test.cc DEPS pif_geometry)
pif_add_test(geometry sphere_image SRCS sphere_image_test.cc DEPS pif_geometry pif_core)
pif_add_test(geometry mirror_sphere SRCS mirror_sphere_test.cc DEPS pif_geometry pif_core)
