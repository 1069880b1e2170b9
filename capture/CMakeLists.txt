# Layer 5: frame sources (V4L2, libcamera, files, synthetic), capture session, journal, coverage;
# the chain's stages: frames to linear radiance, the light log, the near-light build; the tracking
# of a folder of photographs.
pif_add_library(pif_capture
  SRCS
    chain_build.cc
    chain_track.cc
    spot_aim.cc
    frame_radiometry.cc
    image_circle_detect.cc
    light_log.cc
    near_light_sh.cc
    photo_tracking.cc
  DEPS pif_tracker pif_calibration pif_io pif_core ${OpenCV_LIBS})
