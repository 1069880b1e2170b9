pif_add_test(eval tracker_eval SRCS tracker_eval_test.cc DEPS pif_eval)
pif_add_test(eval calibration_eval SRCS calibration_eval_test.cc DEPS pif_eval)
