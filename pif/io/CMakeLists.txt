# Layer 2: file formats and the file boundary (the .pif container, EXR, .lp, JSON).
pif_add_library(pif_io
  SRCS
    atomic_file.cc
    image_file.cc
    lp_file.cc
    rti_capture.cc
  DEPS pif_core nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs OpenEXR::OpenEXR)
