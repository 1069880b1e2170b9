pif_add_test(synth camera SRCS camera_test.cc DEPS pif_synth)
