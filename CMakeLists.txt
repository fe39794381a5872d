cmake_minimum_required(VERSION 3.25)
project(rsslam VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the tracker and the renderer are far too slow unoptimised.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(RSSLAM_WERROR "Treat warnings as errors (CI)" OFF)
option(RSSLAM_NATIVE "Optimise for this machine's CPU (-march=native); never for shipped binaries" OFF)
option(RSSLAM_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(RSSLAM_TSAN "Build with ThreadSanitizer" OFF)
option(RSSLAM_BUILD_TESTS "Build unit and end-to-end tests" ON)
option(RSSLAM_BUILD_BENCH "Build benchmarks" ON)
option(RSSLAM_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Wno-sign-compare)
if(RSSLAM_WERROR)
  add_compile_options(-Werror)
endif()
if(RSSLAM_NATIVE)
  add_compile_options(-march=native)
endif()
if(RSSLAM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(RSSLAM_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(Ceres REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)

include(cmake/RsslamModule.cmake)

if(RSSLAM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_library(rsslam_test_main STATIC tests/support/test_main.cc)
  target_link_libraries(rsslam_test_main PUBLIC GTest::gtest GTest::gmock)
  target_include_directories(rsslam_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  # Every test executable labelled `unit` (rsslam_test adds them), so a build that runs only the
  # unit tests — the sanitizer build — need not compile the end-to-end tests:
  #   cmake --build build-asan --target rsslam_unit_tests
  add_custom_target(rsslam_unit_tests)
endif()

# Every module under src/rsslam/ has its own CMakeLists.txt defining one library target
# rsslam_<module>. Targets are resolved at generate time, so the order here does not matter;
# the allowed dependency direction is DESIGN.md §3 and is enforced by PUBLIC/PRIVATE links.
file(GLOB RSSLAM_MODULE_LISTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/rsslam/*/CMakeLists.txt)
foreach(list ${RSSLAM_MODULE_LISTS})
  get_filename_component(dir ${list} DIRECTORY)
  add_subdirectory(${dir})
endforeach()

add_subdirectory(apps/rsslam)
if(RSSLAM_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(RSSLAM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(RSSLAM_BUILD_FUZZ AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()
