pif_add_test(pif util SRCS util_test.cc DEPS pif_core)
pif_add_test(pif dct SRCS dct_test.cc DEPS pif_core)
pif_add_test(pif codec SRCS codec_test.cc codec_rate_test.cc DEPS pif_core)
