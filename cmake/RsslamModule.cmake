# rsslam_module(NAME SOURCES a.cc b.cc PUBLIC_DEPS ... PRIVATE_DEPS ...)
# Defines library target rsslam_<NAME>; headers are included as "rsslam/<NAME>/x.h".
function(rsslam_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(target rsslam_${name})
  if(M_SOURCES)
    add_library(${target} STATIC ${M_SOURCES})
    target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(${target} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(${target} INTERFACE ${M_PUBLIC_DEPS})
  endif()
  add_library(rsslam::${name} ALIAS ${target})
endfunction()

# rsslam_test(NAME SOURCES x_test.cc LIBS rsslam_foo [LABELS unit])
# One gtest executable per test file group; registered with CTest via gtest_discover_tests so
# each TEST is reported (and can be filtered) on its own.
function(rsslam_test name)
  if(NOT RSSLAM_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} rsslam_test_main)
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  if("unit" IN_LIST T_LABELS)
    add_dependencies(rsslam_unit_tests ${name})
  endif()
  include(GoogleTest)
  # Paths the tests need: the source tree (fixtures), the CLI (end-to-end tests) and the shared
  # real-data folder beside the checkout (tests skip with a reason where it is absent).
  target_compile_definitions(${name} PRIVATE
    RSSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RSSLAM_TEST_TMP="${PROJECT_BINARY_DIR}/test_tmp"
    RSSLAM_CLI="$<TARGET_FILE:rsslam>")
  gtest_discover_tests(${name}
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
    PROPERTIES LABELS "${T_LABELS}"
    DISCOVERY_TIMEOUT 60)
endfunction()
