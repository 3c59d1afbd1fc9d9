cinechaser_add_library(smoothing DEPS cinechaser::core PRIVATE_DEPS Ceres::ceres)
