target_link_libraries(${name} PRIVATE cinechaser::report)
target_compile_definitions(${name} PRIVATE CINECHASER_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
