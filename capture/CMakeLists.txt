# Layer 5: frame sources (V4L2, libcamera, files, synthetic), capture session, journal, coverage.
pif_add_library(pif_capture DEPS pif_tracker pif_core)
