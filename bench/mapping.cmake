# Extra deps of bench/mapping_benchmark.cpp (target ${name}): the simulated depth sensor.
target_link_libraries(${name} PRIVATE cinechaser::simulation)
