# Included once per tests/world/*_test.cpp executable (target: ${lib}_${name}).
# octomap: writing .bt fixtures; dynamicedt3d: the reference distance transform;
# OpenCV imgcodecs: the PNG top view of the default world.
if(NOT TARGET dynamicedt3d)
  find_package(dynamicEDT3D REQUIRED)
endif()
target_link_libraries(${lib}_${name} PRIVATE Ceres::ceres dynamicedt3d octomap octomath ${OpenCV_LIBS})
# online_map_test reaches the online map's private scan keys (libs/world/src/ScanKeys.h).
target_include_directories(${lib}_${name} PRIVATE ${CMAKE_SOURCE_DIR}/libs/world/src)
