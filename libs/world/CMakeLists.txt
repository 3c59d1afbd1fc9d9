cinechaser_add_library(world
  DEPS cinechaser::core cinechaser::io mrpt::maps mrpt::obs mrpt::config Eigen3::Eigen
  PRIVATE_DEPS octomap octomath mrpt::slam Threads::Threads)
