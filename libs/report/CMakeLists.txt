cinechaser_add_library(report DEPS cinechaser::simulation cinechaser::pipeline cinechaser::prediction cinechaser::world cinechaser::io cinechaser::core mrpt::obs mrpt::io mrpt::serialization mrpt::poses mrpt::opengl ${OpenCV_LIBS}
                       PRIVATE_DEPS JPEG::JPEG)
# The raster's shading and its target test are written as loops of selects that GCC vectorises
# only when it may assume floating-point operations do not trap and that sqrt need not set errno
# (the results are the same: no reassociation).
set_source_files_properties(src/OnboardRaster.cpp PROPERTIES COMPILE_OPTIONS
                            "-fno-trapping-math;-fno-math-errno")
