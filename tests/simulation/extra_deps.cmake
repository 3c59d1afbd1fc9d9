# The end-to-end tests also check the folder a run writes (cinechaser::report, above simulation);
# the map-kind tests write their own OctoMaps (octomap).
target_link_libraries(${lib}_${name} PRIVATE cinechaser::report octomap octomath)
