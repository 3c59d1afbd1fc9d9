target_link_libraries(${name} PRIVATE cinechaser::simulation)
target_compile_definitions(${name} PRIVATE CINECHASER_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
