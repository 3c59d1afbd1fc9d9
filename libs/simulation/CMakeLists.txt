cinechaser_add_library(simulation DEPS cinechaser::pipeline cinechaser::prediction cinechaser::world cinechaser::io cinechaser::core PRIVATE_DEPS mrpt::nav mrpt::kinematics)
