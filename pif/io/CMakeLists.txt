# Layer 2: file formats and the file boundary (the .pif container, EXR, .lp, JSON).
pif_add_library(pif_io
  SRCS
    atomic_file.cc
    crc32.cc
    exr_maps.cc
    frame_file.cc
    image_codec.cc
    image_codec_jpeg.cc
    image_codec_png.cc
    image_codec_tiff.cc
    image_file.cc
    lp_file.cc
    pif_file.cc
    pif_read.cc
    pif_tile_coding.cc
    header_lines.cc rti_file.cc ptm_file.cc rti_refit.cc rti_import.cc staged_folder.cc relight_folder.cc
  DEPS pif_core nlohmann_json::nlohmann_json zstd::libzstd_shared OpenEXR::OpenEXR
    opencv_core PNG::PNG JPEG::JPEG TIFF::TIFF)
