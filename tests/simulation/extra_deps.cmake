# The end-to-end tests also check the folder a run writes (cinechaser::report, above simulation).
target_link_libraries(${lib}_${name} PRIVATE cinechaser::report)
