pif_add_test(tracker geometry SRCS geometry_test.cc DEPS pif_tracker)
pif_add_test(tracker highlight SRCS highlight_test.cc DEPS pif_tracker)
