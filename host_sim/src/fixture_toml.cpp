#include "fixture_toml.hpp"

#include "vf/corner_smoothing.hpp"

#include <algorithm>
#include <memory>

namespace vfsim {
namespace {

// A parameter of the table (vf/parameters.hpp), checked against its row.
vf::Real real(const TomlReader& r, const toml::table& t, const std::string& where, const char* key,
              vf::ParamKey row) {
  return static_cast<vf::Real>(r.param(t, where, key, row));
}

vf::Real real_or(const TomlReader& r, const toml::table& t, const std::string& where, const char* key,
                 vf::ParamKey row, vf::Real fallback) {
  return static_cast<vf::Real>(r.param_or(t, where, key, row, fallback));
}

void read_admittance(const TomlReader& r, vf::FixtureConfig& cfg) {
  const toml::table* t = r.table(r.root(), "admittance", "[admittance]", true);
  r.check_keys(*t, "[admittance]", {"c", "c_tau"});
  cfg.admittance.c = real(r, *t, "[admittance]", "c", vf::ParamKey::C);
  cfg.admittance.c_tau = real(r, *t, "[admittance]", "c_tau", vf::ParamKey::CTau);
}

void read_scaling(const TomlReader& r, vf::FixtureConfig& cfg) {
  const toml::table* t = r.table(r.root(), "scaling", "[scaling]", false);
  if (t == nullptr) return;  // k_f = 1 and no clamp
  r.check_keys(*t, "[scaling]", {"s1", "s2", "kappa", "v_max"});
  cfg.scaling.s1 = real(r, *t, "[scaling]", "s1", vf::ParamKey::S1);
  cfg.scaling.s2 = real(r, *t, "[scaling]", "s2", vf::ParamKey::S2);
  cfg.scaling.kappa = real(r, *t, "[scaling]", "kappa", vf::ParamKey::Kappa);
  if (r.has(*t, "v_max"))
    cfg.scaling.v_max = real(r, *t, "[scaling]", "v_max", vf::ParamKey::VMax);
}

void read_polyline(const TomlReader& r, const toml::table& t, const char* where, FixtureFile& file) {
  file.points = r.points(t, where, "points", vf::kDefaultPathCapacity);
  if (file.points.size() < 2)
    r.fail(t.get("points"), where, "points", "a path needs at least 2 points, got " +
                                                 std::to_string(file.points.size()));
  for (std::size_t i = 1; i < file.points.size(); ++i) {
    const vf::Vec3 step = file.points[i] - file.points[i - 1];
    if (vf::unit_or_zero(step).isZero())
      r.fail(t.get("points"), where, "points",
             "points[" + std::to_string(i) + "] repeats points[" + std::to_string(i - 1) +
                 "] (a zero-length segment has no tangent)");
  }
}


// ---- Plane, tube, cone, positioning and task (docs/fixture-format.md) ----

int shape_exponent(const TomlReader& r, const toml::table& t, const std::string& where) {
  if (!r.has(t, "n")) return 1;
  return static_cast<int>(r.integer_param(t, where, "n", vf::ParamKey::ShapeN));
}

bool hard_wall(const TomlReader& r, const toml::table& t, const std::string& where) {
  const toml::node* n = t.get("hard_wall");
  if (n == nullptr) return true;
  if (!n->is_boolean()) r.fail(n, where, "hard_wall", "expected true or false");
  return n->value_or(true);
}

void read_plane(const TomlReader& r, const toml::table& t, const std::string& where, vf::PlaneConfig& p) {
  p.point = r.vec3_param(t, where, "point", vf::ParamKey::PlanePoint);
  p.normal = r.vec3_param(t, where, "normal", vf::ParamKey::PlaneNormal);
  if (vf::unit_or_zero(p.normal).isZero())
    r.fail(t.get("normal"), where, "normal", "must not be the zero vector");
}

void read_tube(const TomlReader& r, const toml::table& t, const std::string& where, vf::TubeConfig& tube) {
  tube.radius_m = real(r, t, where, "radius", vf::ParamKey::TubeRadius);
  tube.epsilon_m = real(r, t, where, "epsilon", vf::ParamKey::Epsilon);
  if (tube.epsilon_m > tube.radius_m)
    r.fail(t.get("epsilon"), where, "epsilon", "must not exceed radius (0 < epsilon <= r)");
  tube.n = shape_exponent(r, t, where);
  tube.hard_wall = hard_wall(r, t, where);
}

void read_cone(const TomlReader& r, const toml::table& t, const std::string& where, vf::ConeConfig& cone,
               const vf::Vec3& target) {
  cone.start = r.vec3_param(t, where, "start", vf::ParamKey::ConeStart);
  if (vf::unit_or_zero(target - cone.start).isZero())
    r.fail(t.get("start"), where, "start", "must differ from target (the cone axis, eq. (22))");
  cone.alpha_deg = real(r, t, where, "alpha_deg", vf::ParamKey::ConeAlphaDeg);
  cone.epsilon_m = real(r, t, where, "epsilon", vf::ParamKey::Epsilon);
  cone.n = shape_exponent(r, t, where);
  cone.hard_wall = hard_wall(r, t, where);
}

vf::FineScheme fine_scheme(const TomlReader& r, const toml::table& t, const std::string& where) {
  if (!r.has(t, "scheme")) return vf::FineScheme::Hard;
  const std::string s = r.string(t, where, "scheme");
  if (s == "free") return vf::FineScheme::Free;
  if (s == "hard") return vf::FineScheme::Hard;
  if (s == "velocity") return vf::FineScheme::Velocity;
  if (s == "acceleration") return vf::FineScheme::Acceleration;
  r.fail(t.get("scheme"), where, "scheme",
         "unknown scheme \"" + s + "\" (known: free, hard, velocity, acceleration)");
}

// [fixture.positioning] or [task.segment.positioning]: S(rho), the
// fine-positioning scheme, the velocity reduction and the tolerance.
void read_positioning(const TomlReader& r, const toml::table& parent, const std::string& parent_where,
                      vf::PositioningConfig& p, vf::FixtureConfig& cfg) {
  const std::string where = parent_where + ".positioning";
  const toml::table* t = r.table(parent, "positioning", where, false);
  if (t == nullptr) return;
  r.check_keys(*t, where, {"sphere_radius", "scheme", "k_c", "k_v", "k_p", "reference_speed", "slow_radius",
                           "slow_floor", "slow_inside_sphere", "tolerance", "smoothing_samples", "control_period"});
  p.sphere_radius_m = real_or(r, *t, where, "sphere_radius", vf::ParamKey::SphereRadius, 0);
  p.scheme = fine_scheme(r, *t, where);
  p.k_c = real_or(r, *t, where, "k_c", vf::ParamKey::KC, p.k_c);
  if (r.has(*t, "k_v")) p.k_v = r.vec3_param(*t, where, "k_v", vf::ParamKey::KV);
  if (r.has(*t, "k_p")) p.k_p = r.vec3_param(*t, where, "k_p", vf::ParamKey::KP);
  p.reference_speed_mps = real_or(r, *t, where, "reference_speed", vf::ParamKey::ReferenceSpeed, 0);
  p.slow_radius_m = real_or(r, *t, where, "slow_radius", vf::ParamKey::SlowRadius, 0);
  p.slow_floor_mps = real_or(r, *t, where, "slow_floor", vf::ParamKey::SlowFloor, p.slow_floor_mps);
  p.slow_inside_sphere = r.boolean_or(*t, where, "slow_inside_sphere", p.slow_inside_sphere);
  if (p.slow_radius_m > 0 && !(cfg.scaling.v_max < vf::kInfinity))
    r.fail(t->get("slow_radius"), where, "slow_radius", "needs [scaling].v_max: the speed it reduces from");
  p.tolerance_m = real_or(r, *t, where, "tolerance", vf::ParamKey::Tolerance, 0);
  if (r.has(*t, "smoothing_samples")) {
    p.smoothing_samples =
        static_cast<std::uint16_t>(r.integer_param(*t, where, "smoothing_samples", vf::ParamKey::SmoothingSamples));
  }
  cfg.control_period_s = real_or(r, *t, where, "control_period", vf::ParamKey::ControlPeriod, cfg.control_period_s);
}

// Optional C1 rounding of the polyline's corners (vf/corner_smoothing.hpp).
void round_polyline(const TomlReader& r, const toml::table& t, const std::string& where, FixtureFile& file) {
  if (!r.has(t, "corner_radius")) return;
  const vf::CornerRounding rounding{
      static_cast<vf::Real>(r.number_in(t, where, "corner_radius", 0, 1, true)),
      r.has(t, "corner_tolerance") ? static_cast<vf::Real>(r.number_in(t, where, "corner_tolerance", 0, 1, true))
                                   : 1e-6F};
  auto in = std::make_unique<vf::PathBuffer<>>();
  auto out = std::make_unique<vf::PathBuffer<>>();
  for (const vf::Vec3& p : file.points) (void)in->append(p);
  if (vf::round_corners(*in, rounding, *out) != vf::RoundingResult::Ok)
    r.fail(t.get("corner_radius"), where, "corner_radius",
           "the rounded path needs more than " + std::to_string(vf::kDefaultPathCapacity) +
               " vertices; use fewer points or a larger corner_tolerance");
  file.points.clear();
  for (std::size_t i = 0; i < out->size(); ++i) file.points.push_back(out->vertex(i));
}

vf::FixtureKind segment_kind(const TomlReader& r, const toml::table& t, const std::string& where) {
  const std::string kind = r.string(t, where, "kind");
  if (kind == "target") return vf::FixtureKind::Target;
  if (kind == "curve") return vf::FixtureKind::Curve;
  if (kind == "plane") return vf::FixtureKind::Plane;
  if (kind == "tube") return vf::FixtureKind::Tube;
  if (kind == "cone") return vf::FixtureKind::Cone;
  r.fail(t.get("kind"), where, "kind",
         "unknown segment kind \"" + kind + "\" (known: target, curve, plane, tube, cone)");
}

vf::AdvanceKind advance_kind(const TomlReader& r, const toml::table& t, const std::string& where) {
  if (!r.has(t, "switch")) return vf::AdvanceKind::Never;
  const std::string s = r.string(t, where, "switch");
  if (s == "never") return vf::AdvanceKind::Never;
  if (s == "sphere") return vf::AdvanceKind::Sphere;
  if (s == "arc_length") return vf::AdvanceKind::ArcLength;
  if (s == "reached") return vf::AdvanceKind::Reached;
  if (s == "sphere_on_path") return vf::AdvanceKind::SphereOnPath;
  r.fail(t.get("switch"), where, "switch",
         "unknown switch \"" + s + "\" (known: never, sphere, arc_length, reached, sphere_on_path)");
}

// [[task.segment]] tables, in order.
void read_task(const TomlReader& r, FixtureFile& file) {
  vf::FixtureConfig& cfg = file.config;
  const toml::table* task = r.table(r.root(), "task", "[task]", true);
  r.check_keys(*task, "[task]", {"segment"});
  const toml::node* list = task->get("segment");
  const toml::array* segments = list != nullptr ? list->as_array() : nullptr;
  if (segments == nullptr || !segments->is_array_of_tables())
    r.fail(list != nullptr ? list : task, "[task]", "segment", "expected [[task.segment]] tables");
  if (segments->empty() || segments->size() > vf::kMaxTaskSegments)
    r.fail(list, "[task]", "segment",
           "a task has 1 to " + std::to_string(vf::kMaxTaskSegments) + " segments, got " +
               std::to_string(segments->size()));
  cfg.task.count = segments->size();
  bool needs_path = false;
  for (std::size_t i = 0; i < segments->size(); ++i) {
    const toml::table& t = *segments->get(i)->as_table();
    const std::string where = "[[task.segment]] #" + std::to_string(i);
    vf::TaskSegment& seg = cfg.task.segments[i];
    seg.kind = segment_kind(r, t, where);
    seg.c_tau = real_or(r, t, where, "c_tau", vf::ParamKey::CTau, cfg.admittance.c_tau);
    const std::initializer_list<std::string_view> common = {"kind", "c_tau", "switch", "switch_radius",
                                                             "switch_center", "switch_s"};
    std::vector<std::string_view> allowed(common);
    switch (seg.kind) {
      case vf::FixtureKind::Target:
        allowed.insert(allowed.end(), {"target", "positioning"});
        break;
      case vf::FixtureKind::Curve:
        allowed.insert(allowed.end(), {"k_d"});
        break;
      case vf::FixtureKind::Plane:
        allowed.insert(allowed.end(), {"k_d", "point", "normal"});
        break;
      case vf::FixtureKind::Tube:
        allowed.insert(allowed.end(), {"k_d", "radius", "epsilon", "n", "hard_wall"});
        break;
      default:
        allowed.insert(allowed.end(), {"k_d", "target", "start", "alpha_deg", "epsilon", "n", "hard_wall", "from_tube", "positioning"});
        break;
    }
    for (const auto& [k, v] : t) {
      if (std::find(allowed.begin(), allowed.end(), k.str()) == allowed.end()) {
        std::string names;
        for (std::string_view a : allowed) names += (names.empty() ? "" : ", ") + std::string(a);
        r.fail(&v, where, k.str(), "unknown key for a " + std::string(vf::fixture_kind_name(seg.kind)) +
                                       " segment (allowed here: " + names + ")");
      }
    }
    if (seg.kind != vf::FixtureKind::Target) seg.k_d = real(r, t, where, "k_d", vf::ParamKey::KD);
    if (vf::uses_path(seg.kind)) needs_path = true;
    if (seg.kind == vf::FixtureKind::Target || seg.kind == vf::FixtureKind::Cone)
      seg.target = r.vec3_param(t, where, "target", vf::ParamKey::Target);
    if (seg.kind == vf::FixtureKind::Plane) read_plane(r, t, where, seg.plane);
    if (seg.kind == vf::FixtureKind::Tube) read_tube(r, t, where, seg.tube);
    if (seg.kind == vf::FixtureKind::Cone) {
      seg.cone.from_tube = r.has(t, "from_tube") && t.get("from_tube")->value_or(false);
      if (r.has(t, "from_tube") && !t.get("from_tube")->is_boolean())
        r.fail(t.get("from_tube"), where, "from_tube", "expected true or false");
      if (seg.cone.from_tube) {
        for (const char* k : {"start", "alpha_deg", "epsilon", "n", "hard_wall"})
          if (r.has(t, k)) r.fail(t.get(k), where, k, "is taken from the tube before it when from_tube = true");
      } else {
        read_cone(r, t, where, seg.cone, seg.target);
      }
    }
    if (seg.kind == vf::FixtureKind::Target || seg.kind == vf::FixtureKind::Cone)
      read_positioning(r, t, where, seg.positioning, cfg);
    seg.advance.kind = advance_kind(r, t, where);
    const bool sphere = seg.advance.kind == vf::AdvanceKind::Sphere || seg.advance.kind == vf::AdvanceKind::SphereOnPath;
    if (sphere) {
      seg.advance.radius_m = real(r, t, where, "switch_radius", vf::ParamKey::SwitchRadius);
      if (r.has(t, "switch_center")) {
        seg.advance.center = r.vec3_param(t, where, "switch_center", vf::ParamKey::SwitchCenter);
      } else {
        // II-B3: the sphere about the target that comes next.
        const toml::table* next = i + 1 < segments->size() ? segments->get(i + 1)->as_table() : nullptr;
        if (next == nullptr || !next->contains("target"))
          r.fail(&t, where, "switch_center", "missing: give it, or follow with a segment that has a target");
        seg.advance.center = r.vec3_param(*next, "[[task.segment]] #" + std::to_string(i + 1), "target", vf::ParamKey::Target);
      }
    }
    const bool takes_s = seg.advance.kind == vf::AdvanceKind::ArcLength || seg.advance.kind == vf::AdvanceKind::SphereOnPath;
    if (takes_s) seg.advance.s_m = real(r, t, where, "switch_s", vf::ParamKey::SwitchS);
    for (const char* k : {"switch_radius", "switch_center"})
      if (!sphere && r.has(t, k))
        r.fail(t.get(k), where, k, "applies to switch = \"sphere\" and \"sphere_on_path\" only");
    if (!takes_s && r.has(t, "switch_s"))
      r.fail(t.get("switch_s"), where, "switch_s", "applies to switch = \"arc_length\" and \"sphere_on_path\" only");
  }
  const toml::table* fixture = r.table(r.root(), "fixture", "[fixture]", true);
  if (needs_path) {
    read_polyline(r, *fixture, "[fixture]", file);
    round_polyline(r, *fixture, "[fixture]", file);
  } else if (r.has(*fixture, "points")) {
    r.fail(fixture->get("points"), "[fixture]", "points", "no curve or tube segment uses a path");
  }
}

void read_fixture(const TomlReader& r, FixtureFile& file) {
  constexpr const char* where = "[fixture]";
  const toml::table* t = r.table(r.root(), "fixture", where, true);
  vf::FixtureConfig& cfg = file.config;
  const std::string kind = r.string(*t, where, "kind");
  if (kind == "none") {
    r.check_keys(*t, where, {"kind"});
    cfg.kind = vf::FixtureKind::None;
  } else if (kind == "target") {
    r.check_keys(*t, where, {"kind", "target", "positioning"});
    cfg.kind = vf::FixtureKind::Target;
    cfg.target = r.vec3_param(*t, where, "target", vf::ParamKey::Target);
    read_positioning(r, *t, where, cfg.positioning, cfg);
  } else if (kind == "curve") {
    r.check_keys(*t, where, {"kind", "points", "k_d"});
    cfg.kind = vf::FixtureKind::Curve;
    cfg.k_d = real(r, *t, where, "k_d", vf::ParamKey::KD);
    read_polyline(r, *t, where, file);
  } else if (kind == "plane") {
    r.check_keys(*t, where, {"kind", "point", "normal", "k_d"});
    cfg.kind = vf::FixtureKind::Plane;
    cfg.k_d = real(r, *t, where, "k_d", vf::ParamKey::KD);
    read_plane(r, *t, where, cfg.plane);
  } else if (kind == "tube") {
    r.check_keys(*t, where, {"kind", "points", "k_d", "radius", "epsilon", "n", "hard_wall", "corner_radius", "corner_tolerance"});
    cfg.kind = vf::FixtureKind::Tube;
    cfg.k_d = real(r, *t, where, "k_d", vf::ParamKey::KD);
    read_tube(r, *t, where, cfg.tube);
    read_polyline(r, *t, where, file);
    round_polyline(r, *t, where, file);
  } else if (kind == "cone") {
    r.check_keys(*t, where, {"kind", "start", "target", "alpha_deg", "epsilon", "n", "hard_wall", "k_d", "positioning"});
    cfg.kind = vf::FixtureKind::Cone;
    cfg.k_d = real(r, *t, where, "k_d", vf::ParamKey::KD);
    cfg.target = r.vec3_param(*t, where, "target", vf::ParamKey::Target);
    read_cone(r, *t, where, cfg.cone, cfg.target);
    read_positioning(r, *t, where, cfg.positioning, cfg);
  } else if (kind == "task") {
    r.check_keys(*t, where, {"kind", "points", "blend_samples", "corner_radius", "corner_tolerance"});
    cfg.kind = vf::FixtureKind::Task;
    if (r.has(*t, "blend_samples")) {
      cfg.task.blend_samples =
          static_cast<std::uint16_t>(r.integer_param(*t, where, "blend_samples", vf::ParamKey::BlendSamples));
    }
    read_task(r, file);
  } else {
    r.fail(t->get("kind"), where, "kind",
           "unknown fixture kind \"" + kind + "\" (known: none, target, curve, plane, tube, cone, task)");
  }
  if (kind != "task" && r.root().contains("task"))
    r.fail(r.root().get("task"), "file", "task", "[[task.segment]] tables need [fixture] kind = \"task\"");
}

}  // namespace

FixtureFile load_fixture_file(const std::string& path) {
  const TomlReader r(path);
  r.check_keys(r.root(), "file", {"admittance", "scaling", "fixture", "task"});
  FixtureFile file;
  read_admittance(r, file.config);
  read_scaling(r, file.config);
  read_fixture(r, file);
  // The core's own check, as a last net under the reader's: it names the key.
  const vf::ConfigProblem problem = vf::check_fixture_config(file.config);
  if (!problem.ok()) {
    const std::string where =
        problem.segment < 0 ? std::string("[fixture]") : "[[task.segment]] #" + std::to_string(problem.segment);
    // The node the problem is about, for its line: the segment's table (or
    // [fixture]), then the key, following dots into sub-tables.
    const toml::node* at = r.root().get("fixture");
    if (problem.segment >= 0) {
      const toml::node* segments = r.root().at_path("task.segment").node();
      const toml::array* list = segments != nullptr ? segments->as_array() : nullptr;
      at = list != nullptr ? list->get(static_cast<std::size_t>(problem.segment)) : nullptr;
    }
    const toml::node* key_node = at != nullptr ? at->at_path(problem.key).node() : nullptr;
    r.fail(key_node != nullptr ? key_node : at, where, problem.key, problem.problem);
  }
  return file;
}

FixtureSession::FixtureSession(const FixtureFile& file)
    : path_(std::make_unique<vf::PathBuffer<>>()),
      tracker_(std::make_unique<vf::ClosestPointTrackerBuffer<>>()),
      fixture_(file.config, path_.get(), tracker_.get()) {
  // load_fixture_file has validated count, finiteness and duplicates.
  for (const vf::Vec3& p : file.points) (void)path_->append(p);
}

vf::FixtureOutput FixtureSession::step(const vf::FixtureInput& in) {
  // Each point's answer is the certified one: the tracker certifies first
  // (within its stated bound), and the fixture's own update at the same point
  // then certifies the same answer at once.
  if (path_->size() >= 2) {
    const std::size_t bound = vf::reacquire_tick_bound(vf::kDefaultPathCapacity);
    for (std::size_t tick = 0; tick < bound; ++tick)
      if (!tracker_->update(*path_, in.x_a).acquiring) break;
  }
  return fixture_.step(in);
}

}  // namespace vfsim
