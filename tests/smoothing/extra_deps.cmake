# The smoothing tests use Eigen directly for their independent QP references, and
# corridor_qp_test reaches the solver's private header (libs/smoothing/src/CorridorQp.h).
target_link_libraries(${lib}_${name} PRIVATE Eigen3::Eigen)
target_include_directories(${lib}_${name} PRIVATE ${CMAKE_SOURCE_DIR}/libs/smoothing/src)
