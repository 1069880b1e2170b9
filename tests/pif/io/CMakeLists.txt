pif_add_test(pif/io atomic_file SRCS atomic_file_test.cc DEPS pif_io)
pif_add_test(pif/io pif_file SRCS pif_file_test.cc DEPS pif_io)
pif_add_test(pif/io exr_maps SRCS exr_maps_test.cc DEPS pif_io)
pif_add_test(pif/io lp_file SRCS lp_file_test.cc DEPS pif_io)
pif_add_test(pif/io image_file SRCS image_file_test.cc DEPS pif_io)
# Seed corpus generator of the .pif reader fuzzer (not a test; see fuzz/README.md).
add_executable(make_pif_corpus make_pif_corpus.cc)
target_link_libraries(make_pif_corpus PRIVATE pif_io)
pif_add_test(pif/io pif_fuzz_regression SRCS pif_fuzz_regression_test.cc DEPS pif_io)
