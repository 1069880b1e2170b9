# Tests mirror the modules; CTest names are module/test_name.Case, so `ctest -R pif/` runs one module.
# Each module's tests are declared in tests/<module>/CMakeLists.txt.
foreach(module pif pif/io synth calibration tracker capture apps)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
