# Tests mirror the modules; CTest names are module/test_name.Case, so `ctest -R pif/` runs one module.
# Each module's tests are declared in tests/<module>/CMakeLists.txt.

# One precompiled header for every test executable (pif_add_test reuses it): GoogleTest and Eigen
# parsed once per build instead of once per test file, in each of CI's two builds.
add_library(pif_test_pch OBJECT pch_anchor.cc)
target_link_libraries(pif_test_pch PRIVATE pif_core GTest::gtest)
target_compile_definitions(pif_test_pch PRIVATE
  PIF_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PIF_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
pif_uninstrumented(pif_test_pch)  # as the tests that reuse it
target_precompile_headers(pif_test_pch PRIVATE
  <gtest/gtest.h> <Eigen/Core> <cmath> <map> <memory> <string> <vector>)
foreach(module pif pif/io geometry dataset synth calibration tracker capture viewer eval apps)
  if(module STREQUAL "apps" AND NOT PIF_APPS)
    continue()  # the commands' tests need the commands
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
