# Layer 5: frame sources (V4L2, libcamera, files, synthetic), capture session, journal, coverage;
# for now the tracking of a folder of photographs.
pif_add_library(pif_capture
  SRCS
    image_circle_detect.cc
    photo_tracking.cc
  DEPS pif_tracker pif_calibration pif_io pif_core ${OpenCV_LIBS})
