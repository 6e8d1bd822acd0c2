#include "vfsim/world/guided_path.hpp"

#include "vf/corner_smoothing.hpp"
#include "vfsim/world/scenario.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

namespace vfsim::world {

double max_corner_turn_deg(const Curve& path) {
  const std::vector<Vec3d>& v = path.vertices3();
  double worst = 0;
  for (std::size_t i = 1; i + 1 < v.size(); ++i) {
    const Vec3d a = (v[i] - v[i - 1]).normalized();
    const Vec3d b = (v[i + 1] - v[i]).normalized();
    const double turn = std::atan2(a.cross(b).norm(), a.dot(b));
    worst = std::max(worst, turn * 180.0 / 3.14159265358979323846);
  }
  return worst;
}

Curve guided_path(const Curve& printed, double corner_radius_m) {
  if (!(corner_radius_m > 0) || max_corner_turn_deg(printed) <= kCornerTurnDeg) return printed;
  // Each corner becomes at most 2^kMaxArcHalvings + 1 vertices.
  constexpr std::size_t kCapacity = 1U << 16;
  const std::size_t per_corner = (std::size_t{1} << vf::kMaxArcHalvings) + 1;
  if (printed.size() * per_corner > kCapacity)
    throw std::invalid_argument("a path with corners may have at most " + std::to_string(kCapacity / per_corner) +
                                " vertices (this one has " + std::to_string(printed.size()) + ")");
  auto in = std::make_unique<vf::PathBuffer<kCapacity>>();
  auto out = std::make_unique<vf::PathBuffer<kCapacity>>();
  for (const Vec3d& p : printed.vertices3()) in->append(p.cast<vf::Real>());
  vf::CornerRounding rounding;
  rounding.radius_m = static_cast<vf::Real>(corner_radius_m);
  if (vf::round_corners(*in, rounding, *out) != vf::RoundingResult::Ok)
    throw std::invalid_argument("cannot round the path's corners");
  std::vector<Vec3d> vertices;
  vertices.reserve(out->size());
  for (std::size_t i = 0; i < out->size(); ++i) vertices.push_back(out->vertex(i).cast<double>());
  return Curve::spatial(std::move(vertices));
}

double followed_corner_radius_m(const Scenario& s) {
  const double r = s.path.corner_radius_m;
  const ControllerSpec& c = s.controller;
  const bool tube = c.fixture == FixtureChoice::Tube || c.fixture == FixtureChoice::TubeThenCone;
  if (!(r > 0) || !tube) return r;
  return std::max(r, c.tube_radius_m > 0 ? c.tube_radius_m : 0.5 * s.path.width_m);
}

}  // namespace vfsim::world
