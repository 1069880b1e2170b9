pif_add_test(apps cli SRCS cli_test.cc DEPS pif_commands)
pif_add_test(apps calibrate_cli SRCS calibrate_cli_test.cc DEPS pif_commands pif_calibration_testing)
