pif_add_test(dataset lp_export SRCS lp_export_test.cc DEPS pif_dataset opencv_imgcodecs)
