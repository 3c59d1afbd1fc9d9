cinechaser_add_library(preplanning DEPS cinechaser::world cinechaser::core mrpt::graphs)
