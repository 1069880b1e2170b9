# Layer 3: camera intrinsics, spheres, table plane, radiometry (issue "Calibration").
pif_add_library(pif_calibration DEPS pif_core Ceres::ceres ${OpenCV_LIBS})
