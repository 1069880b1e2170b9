pif_add_test(pif/io atomic_file SRCS atomic_file_test.cc DEPS pif_io)
pif_add_test(pif/io lp_file SRCS lp_file_test.cc DEPS pif_io)
pif_add_test(pif/io image_file SRCS image_file_test.cc DEPS pif_io)
