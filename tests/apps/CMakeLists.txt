pif_add_test(apps cli SRCS cli_test.cc DEPS pif_commands)
