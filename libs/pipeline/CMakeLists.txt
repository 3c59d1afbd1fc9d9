cinechaser_add_library(pipeline DEPS cinechaser::smoothing cinechaser::world cinechaser::core mrpt::system)
