# libFuzzer targets for every file reader (PIF_FUZZ=ON with clang). Each target is fuzz_<name>, its
# seed corpus lives in fuzz/corpus/<name>, and crashes it found stay as regression tests in tests/.
add_custom_target(fuzz_all)

# pif_add_fuzzer(NAME SRCS a.cc DEPS lib)
function(pif_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SRCS;DEPS" ${ARGN})
  add_executable(fuzz_${name} ${ARG_SRCS})
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${name} PRIVATE ${ARG_DEPS})
  add_dependencies(fuzz_all fuzz_${name})
endfunction()

pif_add_fuzzer(lp_file SRCS lp_file_fuzzer.cc DEPS pif_io)
pif_add_fuzzer(pif_reader SRCS pif_reader_fuzz.cc DEPS pif_io)
pif_add_fuzzer(rti_file SRCS rti_file_fuzzer.cc DEPS pif_io)
pif_add_fuzzer(ptm_file SRCS ptm_file_fuzzer.cc DEPS pif_io)
pif_add_fuzzer(rig_json SRCS rig_json_fuzzer.cc DEPS pif_calibration)
pif_add_fuzzer(track_json SRCS track_json_fuzzer.cc DEPS pif_tracker pif_capture)
pif_add_fuzzer(scene_json SRCS scene_json_fuzzer.cc DEPS pif_synth)
pif_add_fuzzer(image_codec SRCS image_codec_fuzzer.cc DEPS pif_io)
