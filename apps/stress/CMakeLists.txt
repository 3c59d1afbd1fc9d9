add_executable(cinechaser_stress main.cpp RandomChase.cpp)
target_link_libraries(cinechaser_stress PRIVATE cinechaser::report mrpt::tclap)
target_compile_options(cinechaser_stress PRIVATE -Wall -Wextra -Wshadow)
target_compile_definitions(cinechaser_stress PRIVATE CINECHASER_SOURCE_DIR="${cinechaser_SOURCE_DIR}")
