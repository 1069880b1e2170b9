pif_add_test(pif util SRCS util_test.cc DEPS pif_core)
pif_add_test(pif sh SRCS sh_test.cc DEPS pif_core)
pif_add_test(pif sph_grid SRCS sph_grid_test.cc DEPS pif_core)
pif_add_test(pif sh_fit SRCS sh_fit_test.cc DEPS pif_core)
