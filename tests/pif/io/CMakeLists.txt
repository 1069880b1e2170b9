pif_add_test(pif/io atomic_file SRCS atomic_file_test.cc DEPS pif_io)
pif_add_test(pif/io pif_file SRCS pif_file_test.cc DEPS pif_io)
pif_add_test(pif/io exr_maps SRCS exr_maps_test.cc DEPS pif_io)
