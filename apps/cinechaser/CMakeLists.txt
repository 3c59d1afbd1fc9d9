add_executable(cinechaser main.cpp)
target_link_libraries(cinechaser PRIVATE cinechaser::report mrpt::tclap)
target_compile_options(cinechaser PRIVATE -Wall -Wextra -Wshadow)
install(TARGETS cinechaser RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
