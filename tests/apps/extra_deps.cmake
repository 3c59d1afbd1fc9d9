# tests/apps: the app binaries are run through std::system (so they must be built first);
# fuzz_corpus_test replays the libFuzzer targets of fuzz/ over their corpus.
target_link_libraries(${lib}_${name} PRIVATE cinechaser::report)
add_dependencies(${lib}_${name} cinechaser cinechaser_playback cinechaser_stress prediction_eval)
if(name STREQUAL "fuzz_corpus_test")
  foreach(t ini octomap rawlog csv)
    target_sources(${lib}_${name} PRIVATE ${CMAKE_SOURCE_DIR}/fuzz/${t}_fuzzer.cpp)
  endforeach()
  target_sources(${lib}_${name} PRIVATE ${CMAKE_SOURCE_DIR}/fuzz/FuzzScratch.cpp)
  target_compile_definitions(${lib}_${name} PRIVATE CINECHASER_FUZZ_REPLAY)
  target_include_directories(${lib}_${name} PRIVATE ${CMAKE_SOURCE_DIR}/fuzz)
endif()
