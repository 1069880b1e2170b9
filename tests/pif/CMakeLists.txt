pif_add_test(pif util SRCS util_test.cc DEPS pif_core)
