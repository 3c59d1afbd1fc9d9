add_executable(prediction_eval main.cpp)
target_link_libraries(prediction_eval PRIVATE cinechaser::report mrpt::tclap)
target_compile_options(prediction_eval PRIVATE -Wall -Wextra -Wshadow)
install(TARGETS prediction_eval RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
