# Layer 2, above pif/io: the services on datasets. An RTI capture folder loaded into the fitter's
# sample buffer, fitted and coded into a .pif (the build); relighting under any light spec; the
# exports that relight (the .lp folder). pif/io below keeps the file formats and loaders.
pif_add_library(pif_dataset
  SRCS
    lp_export.cc
    rti_build.cc
    rti_capture.cc
    rti_relight.cc
  DEPS pif_io pif_core nlohmann_json::nlohmann_json)
