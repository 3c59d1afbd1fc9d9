cinechaser_add_library(pipeline
  DEPS cinechaser::prediction cinechaser::preplanning cinechaser::smoothing cinechaser::world cinechaser::core mrpt::system)
