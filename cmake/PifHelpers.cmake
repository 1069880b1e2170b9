# Small helpers so each folder's CMakeLists.txt is a short list (STYLE.md habit 1).
include(GoogleTest)

# pif_add_library(NAME SRCS a.cc b.cc DEPS lib1 lib2)
# A static library whose include root is the repository root (#include "pif/sh.h").
function(pif_add_library name)
  cmake_parse_arguments(ARG "" "" "SRCS;DEPS" ${ARGN})
  if(ARG_SRCS)
    add_library(${name} STATIC ${ARG_SRCS})
    target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} PUBLIC ${ARG_DEPS})
  else()
    # An empty target until its issue fills it: it carries only its dependencies.
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} INTERFACE ${ARG_DEPS})
  endif()
endfunction()

# pif_uninstrumented(TARGET): in the sanitizer build, compile TARGET's own files without ASan, UBSan
# or coverage (they still link the runtimes). Used for test code: the libraries a test calls stay
# instrumented, so their bugs are caught, and the test files compile about 3x faster (UBSan alone
# doubles the compile of Eigen-heavy code).
function(pif_uninstrumented target)
  if(PIF_SANITIZE OR PIF_FUZZ)
    target_compile_options(${target} PRIVATE -fno-sanitize=all)
  endif()
endfunction()

# pif_add_test(MODULE NAME SRCS a_test.cc DEPS lib [LABELS slow])
# One GoogleTest executable; each test case is registered in CTest as MODULE/NAME.Case.
function(pif_add_test module name)
  cmake_parse_arguments(ARG "" "" "SRCS;DEPS;LABELS" ${ARGN})
  if("slow" IN_LIST ARG_LABELS AND NOT PIF_SLOW_TESTS)
    return()  # not built at all (the sanitizer build: minutes of compiling saved)
  endif()
  if("pif_commands" IN_LIST ARG_DEPS AND NOT TARGET pif_commands)
    return()  # a test of the commands in a build without them (PIF_APPS=OFF)
  endif()
  set(target test_${module}_${name})
  string(REPLACE "/" "_" target ${target})
  add_executable(${target} ${ARG_SRCS})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE
    PIF_SOURCE_DIR="${PROJECT_SOURCE_DIR}" PIF_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  pif_uninstrumented(${target})
  if(TARGET pif_test_pch)
    target_precompile_headers(${target} REUSE_FROM pif_test_pch)
  endif()
  # One label: gtest_discover_tests keeps only the first item of a list-valued property, so extra
  # labels join the module's with '/' ("apps/slow"); ctest -L / -LE match it as a regex.
  set(label ${module})
  foreach(extra IN LISTS ARG_LABELS)
    string(APPEND label "/${extra}")
  endforeach()
  gtest_discover_tests(${target} TEST_PREFIX "${module}/${name}."
    DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${label}")
endfunction()

# pif_add_benchmark(NAME SRCS a_bench.cc DEPS lib): a Google Benchmark executable (not a test).
function(pif_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SRCS;DEPS" ${ARGN})
  add_executable(bench_${name} ${ARG_SRCS})
  target_link_libraries(bench_${name} PRIVATE ${ARG_DEPS} benchmark::benchmark benchmark::benchmark_main)
endfunction()
