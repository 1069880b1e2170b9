pif_add_test(tracker geometry SRCS geometry_test.cc DEPS pif_tracker)
pif_add_test(tracker highlight SRCS highlight_test.cc DEPS pif_tracker)
pif_add_test(tracker tracker SRCS tracker_test.cc DEPS pif_tracker pif_synth)
pif_add_test(tracker track_cli SRCS track_cli_test.cc DEPS pif_commands)
