add_executable(cinechaser_playback main.cpp)
target_link_libraries(cinechaser_playback PRIVATE cinechaser::report mrpt::tclap)
target_compile_options(cinechaser_playback PRIVATE -Wall -Wextra -Wshadow)
install(TARGETS cinechaser_playback RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
