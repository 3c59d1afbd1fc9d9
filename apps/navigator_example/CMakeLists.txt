add_executable(navigator_example main.cpp)
target_link_libraries(navigator_example PRIVATE cinechaser::pipeline)
target_compile_options(navigator_example PRIVATE -Wall -Wextra -Wshadow)
