pif_add_test(capture photo_tracking SRCS photo_tracking_test.cc DEPS pif_capture)
