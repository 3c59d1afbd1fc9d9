cinechaser_add_library(io DEPS cinechaser::pipeline cinechaser::world cinechaser::core mrpt::obs mrpt::io mrpt::serialization mrpt::maps mrpt::poses ${OpenCV_LIBS} PRIVATE_DEPS z)
