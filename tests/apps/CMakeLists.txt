pif_add_test(apps cli SRCS cli_test.cc DEPS pif_commands)
pif_add_test(apps bench_relight SRCS bench_relight_test.cc DEPS pif_commands)
pif_add_test(apps rti_cli SRCS rti_cli_test.cc DEPS pif_commands)
pif_add_test(apps codec_cli SRCS codec_cli_test.cc DEPS pif_commands)
pif_add_test(apps calibrate_cli SRCS calibrate_cli_test.cc DEPS pif_commands pif_calibration_testing
  pif_synth)
pif_add_test(apps build_near_light SRCS build_near_light_test.cc DEPS pif_commands)
pif_add_test(apps chain SRCS chain_test.cc DEPS pif_commands LABELS slow)
