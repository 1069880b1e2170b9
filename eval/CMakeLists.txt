# Layer 6: the evaluation room. The benches as library functions, EvaluateX(options) -> XReport
# with ToJson, scored against the synthetic truth; apps/ binds their options and prints.
pif_add_library(pif_eval
  SRCS
    calibration_boards.cc
    calibration_edge_offsets.cc
    calibration_eval.cc
    calibration_report.cc
    rti_baselines.cc
    tracker_bench_rig.cc
    tracker_eval.cc
    tracker_real_eval.cc
    tracker_variants.cc
  DEPS pif_capture pif_dataset pif_calibration pif_tracker pif_synth pif_geometry pif_io pif_core
    nlohmann_json::nlohmann_json ${PIF_OPENCV_LIBS} Ceres::ceres)
