# Included for bench/smoother_benchmark.cpp (target: ${name}); the independent QP
# reference lives with the tests (tests/smoothing/QpReference.h).
target_link_libraries(${name} PRIVATE cinechaser::smoothing Eigen3::Eigen)
target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests/smoothing)
