cinechaser_add_library(core DEPS mrpt::poses mrpt::math mrpt::config mrpt::system Eigen3::Eigen)
