#pragma once
// The autonomous operator of a non-planar task ([robot] planar = false).
// III-B's autonomous robot sets its force from the observed path direction
// (AutonomousDriver, through the tracker's tangent); the camera model is
// planar and sees no 3-D path, so this driver pushes with a constant force
// along the route's tangent in 3-D at the tool's closest point, and, once the
// fixture finishes (its finishing segment or fine positioning), straight at
// the route's end, the mark. It corrects only through the fixture, as the
// planar one does.
#include "vfsim/world/curve.hpp"

#include <cstddef>

namespace vfsim::world {

class PathDriver {
 public:
  PathDriver(double force_N, Curve route);
  // The handle force (base frame, N) with the tool tip at tool_tip_m.
  Vec3d force(const Vec3d& tool_tip_m);
  void set_finishing(bool finishing) { finishing_ = finishing; }
  const Curve& route() const { return route_; }

 private:
  double force_N_;
  Curve route_;
  std::size_t hint_ = 0;
  bool finishing_ = false;
};

}  // namespace vfsim::world
