# libFuzzer targets for every parser on this tree. They need clang; scripts/fuzz.sh configures a
# separate build (build-fuzz/) with
#   -DCMAKE_CXX_COMPILER=clang++ -DRSSLAM_BUILD_FUZZ=ON
#   -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined"
# so the libraries under test carry coverage instrumentation too, builds the fuzz_* targets and
# runs each on its seed corpus in fuzz/corpus/<name>/.
#
# A target feeds the fuzzer's bytes to one parser; InputError is the expected answer to bad
# input, anything else (another exception, a sanitizer report, a hang) is a bug.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "RSSLAM_BUILD_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
endif()

function(rsslam_fuzzer name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  add_executable(fuzz_${name} ${name}_fuzzer.cc)
  target_link_libraries(fuzz_${name} PRIVATE ${F_LIBS})
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined
                                              -fno-sanitize-recover=undefined)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endfunction()

rsslam_fuzzer(times_txt LIBS rsslam_io)
rsslam_fuzzer(rgb_txt LIBS rsslam_io)
rsslam_fuzzer(asl_csv LIBS rsslam_io)
rsslam_fuzzer(ply LIBS rsslam_io)
rsslam_fuzzer(calibration LIBS rsslam_io)
rsslam_fuzzer(trajectory LIBS rsslam_io)
