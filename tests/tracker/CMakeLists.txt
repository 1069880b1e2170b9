pif_add_test(tracker geometry SRCS geometry_test.cc DEPS pif_tracker)
