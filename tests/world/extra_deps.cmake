# Included once per tests/world/*_test.cpp executable (target: ${lib}_${name}).
target_link_libraries(${lib}_${name} PRIVATE Ceres::ceres)
