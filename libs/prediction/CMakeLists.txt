cinechaser_add_library(prediction DEPS cinechaser::world cinechaser::core Ceres::ceres)
