# libFuzzer targets, a separate build with clang:
#   CC=clang CXX=clang++ cmake -S fuzz -B build-fuzz -G Ninja && cmake --build build-fuzz
# scripts/fuzz does this and runs each target for a bounded time. The whole project is built
# with -fsanitize=fuzzer-no-link,address (tests and benchmarks off); each target links
# -fsanitize=fuzzer,address. The same sources are replayed over the corpus by
# tests/apps/fuzz_corpus_test.cpp in the ordinary build.
cmake_minimum_required(VERSION 3.16)
project(cinechaser_fuzz LANGUAGES CXX)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "fuzz/: libFuzzer needs clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CINECHASER_BUILD_TESTS OFF CACHE BOOL "" FORCE)
set(CINECHASER_BUILD_BENCH OFF CACHE BOOL "" FORCE)
add_compile_options(-fsanitize=fuzzer-no-link,address -fno-omit-frame-pointer)
add_link_options(-fsanitize=address)
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/.. cinechaser EXCLUDE_FROM_ALL)

foreach(t ini octomap rawlog csv)
  add_executable(${t}_fuzzer ${t}_fuzzer.cpp FuzzScratch.cpp)
  target_link_options(${t}_fuzzer PRIVATE -fsanitize=fuzzer,address)
  target_compile_options(${t}_fuzzer PRIVATE -Wall -Wextra -Wshadow)
endforeach()
target_link_libraries(ini_fuzzer PRIVATE cinechaser::simulation)
target_link_libraries(octomap_fuzzer PRIVATE cinechaser::world)
target_link_libraries(rawlog_fuzzer PRIVATE cinechaser::io)
target_link_libraries(csv_fuzzer PRIVATE cinechaser::io)
