cinechaser_add_library(simulation DEPS cinechaser::pipeline cinechaser::world cinechaser::core)
