cinechaser_add_library(simulation DEPS cinechaser::io cinechaser::pipeline cinechaser::world cinechaser::core PRIVATE_DEPS mrpt::nav mrpt::kinematics)
