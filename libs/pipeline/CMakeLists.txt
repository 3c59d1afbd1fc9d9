cinechaser_add_library(pipeline DEPS cinechaser::world cinechaser::core mrpt::system)
