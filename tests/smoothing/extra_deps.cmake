# The smoothing tests use Eigen directly for their independent QP references.
target_link_libraries(${lib}_${name} PRIVATE Eigen3::Eigen)
