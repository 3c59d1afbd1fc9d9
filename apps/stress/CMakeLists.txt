add_executable(cinechaser_stress main.cpp RandomChase.cpp)
target_link_libraries(cinechaser_stress PRIVATE cinechaser::report mrpt::tclap)
target_compile_options(cinechaser_stress PRIVATE -Wall -Wextra -Wshadow)
