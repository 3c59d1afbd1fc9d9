#include <cinechaser/world/Esdf.h>

#include "EsdfTransform.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

namespace cinechaser {

Esdf Esdf::compute(const OccupancyGrid& grid, const EsdfOptions& options) {
  return build(grid, options, nullptr, nullptr, nullptr);
}

Esdf Esdf::build(const OccupancyGrid& grid, const EsdfOptions& options,
                 std::vector<std::int32_t>* after_row, std::vector<std::int32_t>* after_column,
                 std::vector<std::int32_t>* squared) {
  if (!(options.max_distance > 0)) {
    std::ostringstream os;
    os << "Esdf::compute: max_distance must be > 0, got " << options.max_distance;
    throw std::invalid_argument(os.str());
  }
  if (!(options.max_inside_distance >= 0)) {
    std::ostringstream os;
    os << "Esdf::compute: max_inside_distance must be >= 0 (0: max_distance), got "
       << options.max_inside_distance;
    throw std::invalid_argument(os.str());
  }
  const GridGeometry& g = grid.geometry();
  if (g.empty()) throw std::invalid_argument("Esdf::compute: empty grid");
  Esdf e;
  e.geom_ = g;
  const esdf_detail::Caps caps(static_cast<float>(g.resolution),
                               static_cast<float>(options.max_distance),
                               static_cast<float>(options.insideCap()));
  const int threads = options.threads > 0
                          ? options.threads
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  std::vector<esdf_detail::Sq> local;
  esdf_detail::resizeHuge(e.dist_, g.size());
  esdf_detail::squaredSignedEdt(g, grid.data(), squared ? *squared : local, threads, after_row,
                                after_column, squared != nullptr, e.dist_.data(), caps);
  return e;
}

double Esdf::nearestCellDistance(const mrpt::math::TPoint3D& p) const {
  auto c = geom_.cellOf(p);
  c[0] = std::clamp(c[0], 0, geom_.nx - 1);
  c[1] = std::clamp(c[1], 0, geom_.ny - 1);
  c[2] = std::clamp(c[2], 0, geom_.nz - 1);
  return dist_[geom_.index(c[0], c[1], c[2])];
}

double Esdf::distanceAndGradient(const mrpt::math::TPoint3D& p, Eigen::Vector3d* gradient) const {
  // Forward-mode dual numbers with 3 partials, local to this function.
  struct Dual {
    double a;
    Eigen::Vector3d v;
    Dual(double x = 0) : a(x), v(Eigen::Vector3d::Zero()) {}
    Dual(double x, const Eigen::Vector3d& d) : a(x), v(d) {}
    Dual operator+(const Dual& o) const { return {a + o.a, v + o.v}; }
    Dual operator-(const Dual& o) const { return {a - o.a, v - o.v}; }
    Dual operator*(const Dual& o) const { return {a * o.a, a * o.v + o.a * v}; }
    Dual operator/(const Dual& o) const { return {a / o.a, (v * o.a - a * o.v) / (o.a * o.a)}; }
  };
  const Dual q[3] = {Dual(p.x, Eigen::Vector3d::UnitX()), Dual(p.y, Eigen::Vector3d::UnitY()),
                     Dual(p.z, Eigen::Vector3d::UnitZ())};
  const Dual r = distance<Dual>(q);
  if (gradient) *gradient = r.v;
  return r.a;
}

}  // namespace cinechaser
