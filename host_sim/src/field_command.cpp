#include "field_command.hpp"

#include "csv.hpp"
#include "fixture_toml.hpp"

#include "vf/cli_parse.hpp"
#include "vf/cone.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>

#include <unistd.h>

#ifndef VF_SOURCE_DIR
#define VF_SOURCE_DIR "."
#endif

namespace vfsim {
namespace {

constexpr int kRing = 16;

struct Box {
  double x0, x1, y0, y1;
};

// The geometry's extent in x and y, with a margin.
Box auto_box(const FixtureFile& file) {
  const vf::FixtureConfig& c = file.config;
  std::vector<vf::Vec3> pts = file.points;
  const bool has_target = c.kind == vf::FixtureKind::Target || c.kind == vf::FixtureKind::Cone;
  if (has_target) pts.push_back(c.target);
  if (c.kind == vf::FixtureKind::Cone) pts.push_back(c.cone.start);
  if (c.kind == vf::FixtureKind::Plane) pts.push_back(c.plane.point);
  if (c.kind == vf::FixtureKind::Task)
    for (std::size_t i = 0; i < c.task.count; ++i) pts.push_back(c.task.segments[i].target);
  if (pts.empty()) pts.push_back(vf::Vec3::Zero());
  Box b{1e9, -1e9, 1e9, -1e9};
  for (const vf::Vec3& p : pts) {
    b.x0 = std::min(b.x0, static_cast<double>(p.x()));
    b.x1 = std::max(b.x1, static_cast<double>(p.x()));
    b.y0 = std::min(b.y0, static_cast<double>(p.y()));
    b.y1 = std::max(b.y1, static_cast<double>(p.y()));
  }
  // A target alone: 12 mm around it (the III-A slow-down zone).
  const double span = std::max({b.x1 - b.x0, b.y1 - b.y0, has_target && pts.size() == 1 ? 0.024 : 0.02});
  const double cx = 0.5 * (b.x0 + b.x1);
  const double cy = 0.5 * (b.y0 + b.y1);
  const double half = 0.5 * span * 1.15;
  return {cx - half, cx + half, cy - half, cy + half};
}

// Signed distance to the fixture's wall or reference, for the contour: tube
// |e| - r, cone (|n_perp| - cone) cos(alpha), plane the height, curve the
// distance, target the distance minus rho. NaN when there is none.
double level(const FixtureFile& file, const vf::Path& path, const vf::Vec3& x) {
  const vf::FixtureConfig& c = file.config;
  switch (c.kind) {
    case vf::FixtureKind::Tube:
      return static_cast<double>(vf::closest_point_global(path, x).distance_m - c.tube.radius_m);
    case vf::FixtureKind::Curve:
      return static_cast<double>(vf::closest_point_global(path, x).distance_m);
    case vf::FixtureKind::Cone: {
      const vf::ConeGeometry g = vf::make_cone(c.cone, c.target);
      const vf::ConeState s = vf::cone_state(g, x);
      return static_cast<double>((s.n_perp_norm - s.cone_m) / std::sqrt(1 + g.tan_alpha * g.tan_alpha));
    }
    case vf::FixtureKind::Plane: {
      const vf::PlaneGeometry p = vf::make_plane(c.plane);
      return static_cast<double>(p.normal.dot(x - p.point));
    }
    case vf::FixtureKind::Target:
      return static_cast<double>((c.target - x).norm() - c.positioning.sphere_radius_m);
    case vf::FixtureKind::Task:
      return file.points.size() >= 2 ? static_cast<double>(vf::closest_point_global(path, x).distance_m) : std::nan("");
    case vf::FixtureKind::None:
      break;
  }
  return std::nan("");
}

double band_epsilon(const vf::FixtureConfig& c) {
  if (c.kind == vf::FixtureKind::Tube) return static_cast<double>(c.tube.epsilon_m);
  if (c.kind == vf::FixtureKind::Cone) return static_cast<double>(c.cone.epsilon_m);
  return 0;
}

}  // namespace

int run_field(const std::string& fixture_path, const std::string& out_path, const FieldOptions& options,
              std::ostream& err) {
  FixtureFile file;
  try {
    file = load_fixture_file(fixture_path);
  } catch (const ConfigError& e) {
    err << "vfsim field: " << e.what() << "\n";
    return 2;
  }
  // Every number is used in single precision: NaN would draw "isotropic
  // everywhere", and a value past FLT_MAX becomes infinite.
  auto unusable = [&](const char* option, double x) {
    if (vf::cli::fits_single_precision(x)) return false;
    err << "vfsim field: " << option << " must be a finite number within single precision (|x| <= 3.4e38), got " << x
        << "\n";
    return true;
  };
  if (unusable("--z", options.z_m)) return 2;
  if (options.have_box)
    for (double x : options.box)
      if (unusable("--box", x)) return 2;
  if (options.have_push) {
    for (double x : options.push)
      if (unusable("--push", x)) return 2;
    const vf::Vec3 push(static_cast<vf::Real>(options.push[0]), static_cast<vf::Real>(options.push[1]),
                        static_cast<vf::Real>(options.push[2]));
    // The rings are pushes of the same size: a zero push has no rings, and
    // one whose squared norm overflows has no size.
    if (!std::isfinite(push.squaredNorm()) || !(push.squaredNorm() > 0)) {
      err << "vfsim field: --push must be non-zero and below 1e19 N, got " << options.push[0] << " "
          << options.push[1] << " " << options.push[2] << "\n";
      return 2;
    }
  }
  if (options.grid < 2 || options.grid > 400) {
    err << "vfsim field: --grid must be in [2, 400], got " << options.grid << "\n";
    return 2;
  }
  const Box box = options.have_box ? Box{options.box[0], options.box[1], options.box[2], options.box[3]}
                                   : auto_box(file);
  if (!(box.x1 > box.x0) || !(box.y1 > box.y0)) {
    err << "vfsim field: --box needs x_min < x_max and y_min < y_max\n";
    return 2;
  }
  FixtureSession session(file);
  const vf::FixtureConfig& c = file.config;
  const bool to_target = c.kind == vf::FixtureKind::Target || c.kind == vf::FixtureKind::Cone;
  const vf::Real z = static_cast<vf::Real>(options.z_m);

  std::ostringstream grid;
  grid << "# kind=" << vf::fixture_kind_name(c.kind) << " epsilon=" << format_real(static_cast<vf::Real>(band_epsilon(c)))
       << " file=" << fixture_path;
  // The push the arrows answer, for the picture's legend: fx,fy,fz in N, or
  // 1 N toward the target at each point.
  if (options.have_push)
    grid << " push=" << options.push[0] << "," << options.push[1] << "," << options.push[2];
  else if (to_target)
    grid << " push=toward_target";
  else
    grid << " push=1,0,0";
  grid << "\n";
  grid << "x,y,vx,vy,iso,level,mode";
  for (int k = 0; k < kRing; ++k) grid << ",r" << k << "x,r" << k << "y";
  grid << "\n";
  for (int j = 0; j < options.grid; ++j) {
    for (int i = 0; i < options.grid; ++i) {
      const double fx = static_cast<double>(i) / (options.grid - 1);
      const double fy = static_cast<double>(j) / (options.grid - 1);
      const vf::Vec3 x(static_cast<vf::Real>(box.x0 + fx * (box.x1 - box.x0)),
                       static_cast<vf::Real>(box.y0 + fy * (box.y1 - box.y0)), z);
      vf::Vec3 push(1, 0, 0);
      if (options.have_push) {
        push = vf::Vec3(static_cast<vf::Real>(options.push[0]), static_cast<vf::Real>(options.push[1]),
                        static_cast<vf::Real>(options.push[2]));
      } else if (to_target) {
        const vf::Vec3 toward = vf::unit_or_zero(c.target - x);
        if (!toward.isZero()) push = toward;
      }
      session.reset();
      const vf::FixtureOutput out = session.step({x, push});
      const vf::Real magnitude = push.norm();
      vf::Real v_min = vf::kInfinity;
      vf::Real v_max = 0;
      std::ostringstream ring;
      for (int k = 0; k < kRing; ++k) {
        const float angle = 6.2831853F * static_cast<float>(k) / kRing;
        const vf::Vec3 f(magnitude * std::cos(angle), magnitude * std::sin(angle), 0);
        session.reset();
        const vf::Vec3 v = session.step({x, f}).v;
        // The response along the push: how easily that direction moves.
        const vf::Real along = std::fabs(v.dot(f)) / (magnitude > 0 ? magnitude : vf::Real(1));
        v_min = std::min(v_min, along);
        v_max = std::max(v_max, along);
        ring << ',' << format_real(v.x()) << ',' << format_real(v.y());
      }
      const double lv = level(file, session.path(), x);
      grid << format_real(x.x()) << ',' << format_real(x.y()) << ',' << format_real(out.v.x()) << ','
           << format_real(out.v.y()) << ',' << format_real(v_max > 0 ? v_min / v_max : vf::Real(1)) << ','
           << (std::isnan(lv) ? std::string("nan") : format_real(static_cast<vf::Real>(lv))) << ','
           << vf::mode_name(out.mode) << ring.str() << "\n";
    }
  }
  std::ostringstream geom;
  geom << "what,x,y\n";
  for (const vf::Vec3& p : file.points) geom << "path," << format_real(p.x()) << ',' << format_real(p.y()) << "\n";
  if (to_target) geom << "target," << format_real(c.target.x()) << ',' << format_real(c.target.y()) << "\n";
  if (c.kind == vf::FixtureKind::Cone)
    geom << "start," << format_real(c.cone.start.x()) << ',' << format_real(c.cone.start.y()) << "\n";
  if (c.kind == vf::FixtureKind::Task)
    for (std::size_t i = 0; i < c.task.count; ++i) {
      const vf::TaskSegment& s = c.task.segments[i];
      if (s.kind == vf::FixtureKind::Target || s.kind == vf::FixtureKind::Cone)
        geom << "target," << format_real(s.target.x()) << ',' << format_real(s.target.y()) << "\n";
      if (s.advance.kind == vf::AdvanceKind::Sphere)
        geom << "sphere_" << format_real(s.advance.radius_m) << ',' << format_real(s.advance.center.x()) << ','
             << format_real(s.advance.center.y()) << "\n";
    }

  const bool csv_only = out_path.size() >= 4 && out_path.compare(out_path.size() - 4, 4, ".csv") == 0;
  // A picture's data goes to a temporary directory and is removed after.
  std::filesystem::path temp_dir;
  std::string base;
  if (csv_only) {
    base = out_path.substr(0, out_path.size() - 4);
  } else {
    std::error_code ec;
    temp_dir = std::filesystem::temp_directory_path(ec) /
               ("vfsim-field-" + std::to_string(static_cast<long>(::getpid())));
    std::filesystem::create_directories(temp_dir, ec);
    if (ec) {
      err << "vfsim field: cannot create " << temp_dir << ": " << ec.message() << "\n";
      return 1;
    }
    base = (temp_dir / "field").string();
  }
  const std::string grid_path = base + ".csv";
  const std::string geom_path = base + ".geom.csv";
  {
    std::ofstream g(grid_path);
    std::ofstream h(geom_path);
    g << grid.str();
    h << geom.str();
    if (!g || !h) {
      err << "vfsim field: cannot write " << grid_path << " or " << geom_path << "\n";
      return 1;
    }
  }
  if (csv_only) return 0;
  const std::string script = options.script.empty() ? std::string(VF_SOURCE_DIR) + "/host_sim/plot_field.py"
                                                    : options.script;
  const std::string command = "'" + options.python + "' '" + script + "' '" + grid_path + "' '" + geom_path +
                              "' '" + out_path + "'";
  const int rc = std::system(command.c_str());
  std::error_code ec;
  std::filesystem::remove_all(temp_dir, ec);
  if (rc != 0) {
    err << "vfsim field: the plot script failed (" << command << ")\n";
    return 1;
  }
  return 0;
}

}  // namespace vfsim
