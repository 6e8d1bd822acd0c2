#include "fixture_toml.hpp"

namespace vfsim {
namespace {

void read_admittance(const TomlReader& r, vf::FixtureConfig& cfg) {
  const toml::table* t = r.table(r.root(), "admittance", "[admittance]", true);
  r.check_keys(*t, "[admittance]", {"c", "c_tau"});
  cfg.admittance.c = static_cast<vf::Real>(r.number_in(*t, "[admittance]", "c", 0, 1e6, true));
  cfg.admittance.c_tau = static_cast<vf::Real>(r.number_in(*t, "[admittance]", "c_tau", 0, 1));
}

void read_scaling(const TomlReader& r, vf::FixtureConfig& cfg) {
  const toml::table* t = r.table(r.root(), "scaling", "[scaling]", false);
  if (t == nullptr) return;  // k_f = 1 and no clamp
  r.check_keys(*t, "[scaling]", {"s1", "s2", "kappa", "v_max"});
  cfg.scaling.s1 = static_cast<vf::Real>(r.number_in(*t, "[scaling]", "s1", 0, 1e6, true));
  cfg.scaling.s2 = static_cast<vf::Real>(r.number_in(*t, "[scaling]", "s2", 0, 1e9));
  cfg.scaling.kappa = static_cast<vf::Real>(r.number_in(*t, "[scaling]", "kappa", 0, 1e3));
  if (r.has(*t, "v_max"))
    cfg.scaling.v_max = static_cast<vf::Real>(r.number_in(*t, "[scaling]", "v_max", 0, 1e3, true));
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

void read_fixture(const TomlReader& r, FixtureFile& file) {
  constexpr const char* where = "[fixture]";
  const toml::table* t = r.table(r.root(), "fixture", where, true);
  vf::FixtureConfig& cfg = file.config;
  const std::string kind = r.string(*t, where, "kind");
  if (kind == "none") {
    r.check_keys(*t, where, {"kind"});
    cfg.kind = vf::FixtureKind::None;
  } else if (kind == "target") {
    r.check_keys(*t, where, {"kind", "target"});
    cfg.kind = vf::FixtureKind::Target;
    cfg.target = r.vec3(*t, where, "target");
  } else if (kind == "curve") {
    r.check_keys(*t, where, {"kind", "points", "k_d"});
    cfg.kind = vf::FixtureKind::Curve;
    cfg.k_d = static_cast<vf::Real>(r.number_in(*t, where, "k_d", 0, 1e9));
    read_polyline(r, *t, where, file);
  } else {
    r.fail(t->get("kind"), where, "kind",
           "unknown fixture kind \"" + kind + "\" (known: none, target, curve)");
  }
}

}  // namespace

FixtureFile load_fixture_file(const std::string& path) {
  const TomlReader r(path);
  r.check_keys(r.root(), "file", {"admittance", "scaling", "fixture"});
  FixtureFile file;
  read_admittance(r, file.config);
  read_scaling(r, file.config);
  read_fixture(r, file);
  return file;
}

FixtureSession::FixtureSession(const FixtureFile& file)
    : path_(std::make_unique<vf::PathBuffer<>>()),
      tracker_(std::make_unique<vf::ClosestPointTrackerBuffer<>>()),
      fixture_(file.config, path_.get(), tracker_.get()) {
  // load_fixture_file has validated count, finiteness and duplicates.
  for (const vf::Vec3& p : file.points) (void)path_->append(p);
}

}  // namespace vfsim
