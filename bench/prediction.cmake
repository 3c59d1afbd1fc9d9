# Included for bench/prediction_benchmark.cpp (target: ${name}).
target_link_libraries(${name} PRIVATE cinechaser::prediction)
target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests/prediction)
