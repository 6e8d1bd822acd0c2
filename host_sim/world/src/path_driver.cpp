#include "vfsim/world/path_driver.hpp"

#include <utility>

namespace vfsim::world {

PathDriver::PathDriver(double force_N, Curve route) : force_N_(force_N), route_(std::move(route)) {}

Vec3d PathDriver::force(const Vec3d& tool_tip_m) {
  if (route_.empty()) return Vec3d::Zero();
  if (finishing_) {
    const Vec3d to_mark = route_.point3_at(route_.length_m()) - tool_tip_m;
    const double d = to_mark.norm();
    return d > 0 ? Vec3d(force_N_ / d * to_mark) : Vec3d::Zero();
  }
  const CurvePoint cp = route_.closest3_near(tool_tip_m, hint_);
  hint_ = cp.segment;
  return force_N_ * cp.tangent3;
}

}  // namespace vfsim::world
