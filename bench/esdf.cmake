# Extra deps of bench/esdf_benchmark.cpp (target ${name}): the world library and the
# DynamicEDT3D baseline (tests/common/DynamicEdtReference.h).
if(NOT TARGET dynamicedt3d)
  find_package(dynamicEDT3D REQUIRED)
endif()
target_link_libraries(${name} PRIVATE cinechaser::world dynamicedt3d octomap octomath)
target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests/common)
