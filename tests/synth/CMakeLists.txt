pif_add_test(synth render SRCS render_test.cc DEPS pif_synth)
pif_add_test(synth sensor SRCS sensor_test.cc DEPS pif_synth)
pif_add_test(synth scene SRCS scene_test.cc DEPS pif_synth pif_commands)
