# Tests mirror the modules; CTest names are module/test_name.Case, so `ctest -R pif/` runs one module.
pif_add_test(pif util SRCS pif/util_test.cc DEPS pif_core)
pif_add_test(pif/io atomic_file SRCS pif/io/atomic_file_test.cc DEPS pif_io)
pif_add_test(apps cli SRCS apps/cli_test.cc DEPS pif_commands)
