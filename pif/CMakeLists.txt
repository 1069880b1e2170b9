# Layer 1: the pif core. Eigen only: no OpenCV, Ceres, OpenEXR, camera or file-format code here.
pif_add_library(pif_core
  SRCS
    codec.cc
    codec_decode.cc
    codec_orders.cc
    codec_rate.cc
    dct.cc
    image.cc
    sh.cc
    sph_grid.cc
    srgb.cc
    sh_fit.cc
    sh_order.cc
    relight.cc
    relight_local.cc
    height_field.cc
    util/huge_pages.cc
    util/process_stats.cc
    util/progress.cc
    util/random.cc
    util/status.cc
  DEPS Eigen3::Eigen)
# sqrt without errno: the local-light kernel's loops vectorise (no result changes).
set_source_files_properties(relight_local.cc PROPERTIES COMPILE_OPTIONS -fno-math-errno)
