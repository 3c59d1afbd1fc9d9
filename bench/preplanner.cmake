# Extra deps of bench/preplanner_benchmark.cpp (target ${name}): the preplanner, the world
# loaders, and Boost Graph Library (header-only, benchmark-only) as the paper's search baseline.
find_package(Boost REQUIRED)
target_link_libraries(${name} PRIVATE cinechaser::preplanning cinechaser::world Boost::headers)
