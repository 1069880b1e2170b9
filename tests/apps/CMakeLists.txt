pif_add_test(apps cli SRCS cli_test.cc DEPS pif_commands)
pif_add_test(apps bench_relight SRCS bench_relight_test.cc DEPS pif_commands)
pif_add_test(apps rti_cli SRCS rti_cli_test.cc DEPS pif_commands)
pif_add_test(apps bench_all SRCS bench_all_test.cc DEPS pif_commands)
pif_add_test(apps codec_cli SRCS codec_cli_test.cc DEPS pif_commands)
pif_add_test(apps coverage_cli SRCS coverage_cli_test.cc DEPS pif_commands opencv_imgcodecs)
pif_add_test(apps calibrate_cli SRCS calibrate_cli_test.cc DEPS pif_commands pif_calibration_testing
  pif_synth opencv_imgcodecs)
pif_add_test(apps build_near_light SRCS build_near_light_test.cc DEPS pif_commands)
pif_add_test(apps chain SRCS chain_test.cc DEPS pif_commands LABELS slow)
pif_add_test(apps capture SRCS capture_test.cc DEPS pif_commands)
# The kill -9 test runs the real binary as a child process.
target_compile_definitions(test_apps_capture PRIVATE PIF_BINARY="$<TARGET_FILE:pif>")
add_dependencies(test_apps_capture pif)
# The closed coverage loop renders ~100 frames: Release only (see .ci/run on slow tests).
pif_add_test(apps capture_loop SRCS capture_loop_test.cc DEPS pif_commands LABELS slow)
pif_add_test(apps relight_truth SRCS relight_truth_test.cc DEPS pif_commands)
# A reduced pif run renders and calibrates for about a minute: Release only (see .ci/run).
pif_add_test(apps run_report SRCS run_report_test.cc DEPS pif_commands LABELS slow)
