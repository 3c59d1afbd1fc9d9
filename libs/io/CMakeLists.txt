cinechaser_add_library(io DEPS cinechaser::core mrpt::obs mrpt::io mrpt::serialization mrpt::maps mrpt::poses PRIVATE_DEPS z)
