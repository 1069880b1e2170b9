pif_add_test(capture photo_tracking SRCS photo_tracking_test.cc DEPS pif_capture)
pif_add_test(capture near_light_sh SRCS near_light_sh_test.cc DEPS pif_capture)
pif_add_test(capture spot_aim SRCS spot_aim_test.cc DEPS pif_capture)
pif_add_test(capture light_log SRCS light_log_test.cc DEPS pif_capture)
