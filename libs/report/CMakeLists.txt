cinechaser_add_library(report DEPS cinechaser::simulation cinechaser::pipeline cinechaser::prediction cinechaser::world cinechaser::io cinechaser::core mrpt::obs mrpt::io mrpt::serialization mrpt::poses mrpt::opengl ${OpenCV_LIBS}
                       PRIVATE_DEPS JPEG::JPEG)
# The raster's shading is written as loops of selects that GCC vectorises only when it may
# assume floating-point operations do not trap (the results are the same: no reassociation).
set_source_files_properties(src/OnboardRaster.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
