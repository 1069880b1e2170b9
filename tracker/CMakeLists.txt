# Layer 4: highlight detection, light direction and position, Ceres refinement (issue "The tracker").
pif_add_library(pif_tracker DEPS pif_calibration pif_core)
