#include "vfsim/world/stress.hpp"

#include "vfsim/world/guided_path.hpp"
#include "vfsim/world/random.hpp"
#include "vfsim/world/scenario.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <mutex>
#include <sstream>
#include <thread>

namespace vfsim::world {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kHalfBox_m = 0.034;        // paths fit in +-34 mm (the paper's sine spans +-35 mm)
constexpr double kNonAdjacentGap_m = 0.006; // random polylines keep their legs this far apart
constexpr double kVMax_mps = 0.010;         // the macro saturation speed (III-A)
constexpr double kHelixTurnGap_m = 0.002;   // a helix's turns lie this much farther apart than a tube's diameter

std::string num(double x) {
  std::ostringstream o;
  o << std::setprecision(9) << x;
  return o.str();
}

std::string point(const Vec2d& p) { return "[" + num(p.x()) + ", " + num(p.y()) + "]"; }

std::string points(const std::vector<Vec2d>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + point(v[i]);
  return s + "]";
}

Vec2d heading(double a) { return {std::cos(a), std::sin(a)}; }

double polyline_length(const std::vector<Vec2d>& v) {
  double l = 0;
  for (std::size_t i = 1; i < v.size(); ++i) l += (v[i] - v[i - 1]).norm();
  return l;
}

// Centres the points on the origin and shrinks them to fit the box.
void fit_box(std::vector<Vec2d>& v) {
  Vec2d lo = v.front(), hi = v.front();
  for (const Vec2d& p : v) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Vec2d mid = 0.5 * (lo + hi);
  const double half = 0.5 * (hi - lo).maxCoeff();
  const double scale = half > kHalfBox_m ? kHalfBox_m / half : 1.0;
  for (Vec2d& p : v) p = (p - mid) * scale;
}

double point_segment_distance(const Vec2d& p, const Vec2d& a, const Vec2d& b) {
  const Vec2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

// Whether segments i and j (not neighbours) come closer than `gap`,
// sampled every 0.25 mm along each.
bool legs_too_close(const std::vector<Vec2d>& v, double gap) {
  for (std::size_t i = 0; i + 1 < v.size(); ++i)
    for (std::size_t j = i + 2; j + 1 < v.size(); ++j)
      for (int side = 0; side < 2; ++side) {
        const Vec2d& a = side ? v[j] : v[i];
        const Vec2d& b = side ? v[j + 1] : v[i + 1];
        const Vec2d& c = side ? v[i] : v[j];
        const Vec2d& d = side ? v[i + 1] : v[j + 1];
        const int n = std::max(1, static_cast<int>((b - a).norm() / 2.5e-4));
        for (int k = 0; k <= n; ++k)
          if (point_segment_distance(a + (b - a) * (static_cast<double>(k) / n), c, d) < gap) return true;
      }
  return false;
}

// A polyline with 3 to 6 legs of 10 to 20 mm, each turn 0 to 175 degrees
// either way; redrawn while two legs that are not neighbours come within
// kNonAdjacentGap_m (a path that crosses itself has no single closest point).
std::vector<Vec2d> random_polyline(Random& rng) {
  std::vector<Vec2d> v;
  for (int attempt = 0; attempt < 50; ++attempt) {
    v.assign(1, Vec2d::Zero());
    double a = rng.uniform(0, 2 * kPi);
    const int legs = 3 + static_cast<int>(rng.uniform(0, 4));
    for (int i = 0; i < legs; ++i) {
      if (i > 0) a += (rng.uniform() < 0.5 ? -1 : 1) * rng.uniform(0, 175) * kPi / 180;
      v.push_back(v.back() + rng.uniform(0.010, 0.020) * heading(a));
    }
    if (!legs_too_close(v, kNonAdjacentGap_m)) break;
  }
  fit_box(v);
  return v;
}

// Two legs of 20 to 40 mm whose centre lines are 2 r to 2 r + 3 mm apart.
std::vector<Vec2d> random_hairpin(Random& rng, double r) {
  const double leg = rng.uniform(0.020, 0.040);
  const double gap = rng.uniform(2 * r, 2 * r + 0.003);
  std::vector<Vec2d> v = {{0, 0}, {leg, 0}, {leg, gap}, {0, gap}};
  const double a = rng.uniform(0, 2 * kPi);
  for (Vec2d& p : v) p = Vec2d(std::cos(a) * p.x() - std::sin(a) * p.y(), std::sin(a) * p.x() + std::cos(a) * p.y());
  fit_box(v);
  return v;
}

// An inward Archimedean spiral from 12-25 mm down to 4 mm radius in 1 to 2
// turns, sampled every 0.2 mm of arc.
std::vector<Vec2d> random_spiral(Random& rng) {
  const double r0 = rng.uniform(0.012, 0.025);
  const double r1 = 0.004;
  const double turns = rng.uniform(1.0, 2.0);
  const double phase = rng.uniform(0, 2 * kPi);
  const double sense = rng.uniform() < 0.5 ? -1.0 : 1.0;
  std::vector<Vec2d> v;
  const double theta_end = 2 * kPi * turns;
  for (double theta = 0; theta <= theta_end;) {
    const double r = r0 + (r1 - r0) * theta / theta_end;
    v.push_back(r * heading(phase + sense * theta));
    theta += 2e-4 / r;
  }
  return v;
}

std::string operator_table(const std::string& op, double speed_mps) {
  if (op == "autonomous") return "[operator]\nkind = \"autonomous\"\nforce_N = 10.0\n";
  return "[operator]\nkind = \"human\"\npreferred_speed_m_per_s = " + num(speed_mps) + "\n";
}

std::string point3(const Vec3d& p) { return "[" + num(p.x()) + ", " + num(p.y()) + ", " + num(p.z()) + "]"; }

// A drawn task, as the scenario file states it.
struct TaskDraw {
  std::string path_table;  // the [path] keys
  double length_m = 0;
  Vec3d start = Vec3d::Zero();
  Vec3d target = Vec3d::Zero();
  bool planar = true;
  double tube_radius_m = 0;
  double speed_mps = 0;    // the human model's
};

// The scenario file of case `c` (family, fixture, operator and c_tau drawn)
// for the task `d`. Draws the switching sphere and the fine-positioning
// scheme from `rng`, in that order.
std::string case_toml(const StressCase& c, std::uint64_t seed, const TaskDraw& d, Random& rng) {
  const bool follow = c.fixture == "curve" || c.fixture == "tube";
  const bool tube = c.fixture == "tube" || c.fixture == "tube_then_cone";
  const double r = d.tube_radius_m;
  auto at = [&](const Vec3d& p) { return d.planar ? point(Vec2d(p.head<2>())) : point3(p); };
  const double op_speed = c.op == "autonomous" ? kVMax_mps : d.speed_mps;
  const double duration = std::ceil(3.0 * d.length_m / op_speed + (follow ? 15.0 : 45.0));
  std::ostringstream t;
  t << "# vfsim stress case " << c.index << " of seed " << seed << ": " << c.family << ", " << c.fixture << ", "
    << c.op << ", c_tau = " << num(c.c_tau) << "\n";
  t << "[scenario]\nname = \"" << c.name << "\"\nseed = " << c.seed << "\nduration_s = " << num(duration)
    << "\ntick_hz = 1000\n\n";
  t << "[path]\n" << d.path_table;
  if (tube) t << "width_m = " << num(2 * r) << "\n";
  t << "\n[task]\n";
  if (follow) {
    t << "kind = \"follow\"\nstart_m = " << at(d.start) << "\n";
  } else {
    t << "kind = \"position\"\nstart_m = " << at(d.start) << "\ntarget_m = " << at(d.target) << "\n";
    if (c.fixture != "cone") t << "along_path = true\n";
  }
  t << "\n[controller]\nfixture = \"" << c.fixture << "\"\nc_tau = " << num(c.c_tau)
    << "\nk_d = 1000.0\nc = 1.0\ns1 = 0.0008\ns2_s_per_m = 3.0\nkappa_m_per_s = 0.002\nv_max_m_per_s = "
    << num(kVMax_mps) << "\n";
  if (tube) t << "tube_radius_m = " << num(r) << "\nepsilon_m = " << num(r / 4) << "\n";
  if (c.fixture == "tube_then_cone" || c.fixture == "curve_then_target")
    t << "switch_radius_m = " << num(rng.uniform(std::max(0.004, 2 * r), 0.010)) << "\n";
  if (!follow) {
    const char* schemes[] = {"free", "hard", "velocity", "acceleration"};
    t << "reached_tolerance_m = 5e-6\n\n[controller.positioning]\nsphere_radius_m = 0.001\nscheme = \""
      << schemes[static_cast<int>(rng.uniform(0, 4))] << "\"\nslow_radius_m = 0.010\nslow_floor_m_per_s = 0.0001\n";
  }
  if (d.planar) t << "\n[camera]\npixel_footprint_m = 0.066e-3\n";
  else t << "\n[robot]\nplanar = false\n";
  t << "\n" << operator_table(c.op, d.speed_mps);
  return t.str();
}

}  // namespace

StressCase make_stress_case(std::uint64_t seed, std::uint64_t index) {
  StressCase c;
  c.index = index;
  Random rng(derive_seed(seed, "stress", index));
  c.seed = rng.next_u64() >> 33;  // a positive integer for [scenario] seed
  c.name = "stress_" + std::to_string(seed) + "_" + std::to_string(index);
  const double r = rng.uniform(0.001, 0.002);  // tube radius
  const int family = static_cast<int>(rng.uniform(0, 4));
  std::ostringstream path;
  std::vector<Vec2d> vertices;
  if (family == 3) {
    c.family = "sine";
    const double amplitude = rng.uniform(0.002, 0.030);
    const double wavelength = rng.uniform(0.015, 0.100);
    // As much of one wavelength-scaled span as keeps the path under 150 mm.
    double span = 0.068;
    for (;;) {
      const Curve s = Curve::sine(amplitude, wavelength, 0.5 * span, -0.5 * span);
      if (s.length_m() <= 0.150 || span < 0.010) {
        vertices = s.vertices();
        break;
      }
      span *= 0.8;
    }
    path << "kind = \"sine\"\namplitude_m = " << num(amplitude) << "\nwavelength_m = " << num(wavelength)
         << "\nx_start_m = " << num(0.5 * span) << "\nx_end_m = " << num(-0.5 * span) << "\n";
  } else {
    vertices = family == 0 ? random_polyline(rng) : family == 1 ? random_hairpin(rng, r) : random_spiral(rng);
    c.family = family == 0 ? "polyline" : family == 1 ? "hairpin" : "spiral";
    path << "kind = \"polyline\"\npoints_m = " << points(vertices) << "\n";
  }
  TaskDraw d;
  d.path_table = path.str();
  d.length_m = polyline_length(vertices);
  d.start = Vec3d(vertices.front().x(), vertices.front().y(), 0.0);
  d.tube_radius_m = r;

  // Fixture and operator. Position tasks (a target drawn on the path) go
  // with the human model; the autonomous operator pushes along the
  // tracker's tangent, so it follows (and, with c_tau near 1, hardly
  // corrects: it is drawn with c_tau in [0, 0.5]).
  const int fixture = static_cast<int>(rng.uniform(0, 5));
  const char* fixtures[] = {"curve", "tube", "cone", "curve_then_target", "tube_then_cone"};
  c.fixture = fixtures[fixture];
  const bool follow = fixture <= 1;
  c.op = follow && rng.uniform() < 0.5 ? "autonomous" : "human";
  const bool hard = rng.uniform() < 1.0 / 3.0;
  c.c_tau = hard ? 0.0 : rng.uniform(0.0, c.op == "autonomous" ? 0.5 : 1.0);
  d.speed_mps = rng.uniform(0.003, 0.010);
  const Curve curve(vertices);
  const Vec2d target = curve.point_at(rng.uniform(0.5, 0.9) * d.length_m);
  d.target = Vec3d(target.x(), target.y(), 0.0);
  c.toml = case_toml(c, seed, d, rng);
  return c;
}

StressCase make_helix_stress_case(std::uint64_t seed, std::uint64_t index) {
  StressCase c;
  c.index = index;
  Random rng(derive_seed(seed, "stress-helix", index));
  c.seed = rng.next_u64() >> 33;
  c.name = "stress_" + std::to_string(seed) + "_h" + std::to_string(index);
  c.family = "helix";
  TaskDraw d;
  d.planar = false;
  d.tube_radius_m = rng.uniform(0.001, 0.002);
  const double radius = rng.uniform(0.004, 0.010);
  // Turns kHelixTurnGap_m farther apart than a tube's diameter: the closest
  // point of a tube about one turn is never on the next.
  const double pitch = rng.uniform(2 * d.tube_radius_m + kHelixTurnGap_m, 0.012);
  const double turns = (rng.uniform() < 0.5 ? -1.0 : 1.0) * rng.uniform(0.75, 2.0);
  const double phase_deg = rng.uniform(-180, 180);
  std::ostringstream path;
  path << "kind = \"helix\"\nradius_m = " << num(radius) << "\npitch_m = " << num(pitch) << "\nturns = " << num(turns)
       << "\nphase_deg = " << num(phase_deg) << "\n";
  d.path_table = path.str();
  const Curve helix = Curve::helix(radius, pitch, turns, Vec2d::Zero(), 0.0, phase_deg * kPi / 180.0);
  d.length_m = helix.length_m();
  d.start = helix.point3_at(0);
  d.target = helix.point3_at(rng.uniform(0.5, 0.9) * d.length_m);
  const char* fixtures[] = {"tube", "cone", "tube_then_cone"};
  c.fixture = fixtures[static_cast<int>(rng.uniform(0, 3))];
  c.op = "autonomous";
  c.c_tau = rng.uniform() < 1.0 / 3.0 ? 0.0 : rng.uniform(0.0, 0.5);
  c.toml = case_toml(c, seed, d, rng);
  return c;
}

double stress_error_bound_m(const Scenario& s) {
  const Curve printed = s.path.build();
  const Curve guided = guided_path(printed, followed_corner_radius_m(s));
  // How far the guided path departs from the printed one (its corners cut).
  double deviation = 0;
  for (const Vec3d& p : guided.vertices3()) deviation = std::max(deviation, printed.closest3(p).distance_m);
  const ControllerSpec& c = s.controller;
  const double r = c.tube_radius_m > 0 ? c.tube_radius_m : 0.5 * s.path.width_m;
  if (c.fixture == FixtureChoice::Tube) return deviation + r + (c.c_tau == 0 ? 0.3e-3 : 2e-3);
  return deviation + 2e-3;
}

StressVerdict check_invariants(const Scenario& s, const RunMetrics& m) {
  StressVerdict v;
  auto fail = [&](const char* invariant, const std::string& detail) {
    if (!v.passed) return;
    v.passed = false;
    v.invariant = invariant;
    v.detail = detail;
  };
  const bool position = s.task.kind == TaskSpec::Kind::Position;
  if (!m.completed) fail("completes", m.failure.empty() ? "not completed" : m.failure);
  if (m.faults != 0) fail("no_fault", std::to_string(m.faults) + " fault onset(s), bits " + std::to_string(m.fault_bits));
  const bool hard = s.controller.c_tau == 0 &&
                    (s.controller.fixture == FixtureChoice::Tube || s.controller.fixture == FixtureChoice::Cone ||
                     s.controller.fixture == FixtureChoice::TubeThenCone);
  if (hard && m.exits != 0) fail("no_exit", std::to_string(m.exits) + " ticks outside the hard wall");
  if (position && !m.reached_target) fail("target", "the target was not reached");
  if (!position) {
    v.error_bound_m = stress_error_bound_m(s);
    if (m.true_max_error_m > v.error_bound_m)
      fail("error_bound", "max error " + num(m.true_max_error_m * 1e3) + " mm > bound " + num(v.error_bound_m * 1e3) + " mm");
  }
  return v;
}

int stress_command(const std::string& out_dir, const StressCommandOptions& opt, std::ostream& out,
                   std::ostream& err) {
  if (opt.count < 1) {
    err << "vfsim stress: --count must be >= 1\n";
    return 2;
  }
  if (opt.helix_count < -1) {
    err << "vfsim stress: --helix-count must be >= 0\n";
    return 2;
  }
  const int helix_count = opt.helix_count >= 0 ? opt.helix_count : opt.count / 5;
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path dir(out_dir);
  const fs::path work = dir / "cases";
  const fs::path failures_dir = dir / "failures";
  fs::create_directories(work, ec);
  if (!ec) fs::create_directories(failures_dir, ec);
  if (ec) {
    err << "vfsim stress: cannot create " << out_dir << ": " << ec.message() << "\n";
    return 2;
  }
  struct Row {
    StressCase c;
    StressVerdict v;
    RunMetrics m;
  };
  std::vector<Row> rows(static_cast<std::size_t>(opt.count) + static_cast<std::size_t>(helix_count));
  const auto planar_count = static_cast<std::size_t>(opt.count);
  std::atomic<std::size_t> next{0};
  std::atomic<int> finished{0};
  std::mutex err_mutex;
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&]() {
    for (std::size_t i = next++; i < rows.size(); i = next++) {
      Row& row = rows[i];
      row.c = i < planar_count ? make_stress_case(opt.seed, i) : make_helix_stress_case(opt.seed, i - planar_count);
      const fs::path file = work / (row.c.name + ".toml");
      {
        std::ofstream f(file);
        f << row.c.toml;
      }
      try {
        const Scenario s = load_scenario(file.string());
        RunOptions ro;
        ro.record_trace = false;
        ro.hash_trace = false;
        row.m = run_once(s, 0, 0, ro).metrics;
        row.v = check_invariants(s, row.m);
      } catch (const std::exception& e) {
        row.v.passed = false;
        row.v.invariant = "scenario";
        row.v.detail = e.what();
      }
      std::error_code e2;
      if (row.v.passed) fs::remove(file, e2);
      else fs::rename(file, failures_dir / file.filename(), e2);
      const int done = ++finished;
      std::lock_guard<std::mutex> lock(err_mutex);
      err << "stress " << done << "/" << rows.size() << ": " << row.c.name << " " << row.c.family << " " << row.c.fixture
          << " " << row.c.op << " c_tau " << num(row.c.c_tau) << ": "
          << (row.v.passed ? "ok" : "FAIL " + row.v.invariant) << " (" << num(row.m.time_s) << " s)\n";
    }
  };
  const int threads =
      opt.threads > 0 ? opt.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (std::size_t i = 0; i < std::min<std::size_t>(static_cast<std::size_t>(threads), rows.size()); ++i)
    pool.emplace_back(worker);
  for (auto& th : pool) th.join();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fs::remove(work, ec);

  std::size_t failed = 0;
  double simulated_s = 0;
  std::ostringstream table;
  table << "| case | seed | path | fixture | operator | c_tau | invariant | detail |\n|---|---|---|---|---|---|---|---|\n";
  for (const Row& row : rows) {
    simulated_s += row.m.time_s;
    if (row.v.passed) continue;
    ++failed;
    table << "| " << row.c.name << " | " << row.c.seed << " | " << row.c.family << " | " << row.c.fixture << " | "
          << row.c.op << " | " << num(row.c.c_tau) << " | " << row.v.invariant << " | " << row.v.detail << " |\n";
  }
  std::ostringstream summary;
  summary << "vfsim stress --count " << opt.count << " --helix-count " << helix_count << " --seed " << opt.seed << ": "
          << failed << " of " << rows.size() << " tasks failed an invariant; " << num(simulated_s) << " simulated s in " << num(wall_s) << " wall s\n";
  {
    std::ofstream md(dir / "failures.md");
    md << "# " << summary.str() << "\nEach failing case is in failures/ (replay: vfsim run failures/NAME.toml --out DIR).\n\n"
       << (failed ? table.str() : "No failures.\n");
    std::ofstream js(dir / "stress.json");
    js << "{\"count\": " << opt.count << ", \"helix_count\": " << helix_count << ", \"seed\": " << opt.seed << ", \"failures\": " << failed
       << ", \"simulated_s\": " << num(simulated_s) << ", \"wall_s\": " << num(wall_s) << ", \"failed_cases\": [";
    bool first = true;
    for (const Row& row : rows) {
      if (row.v.passed) continue;
      js << (first ? "" : ", ") << "{\"name\": \"" << row.c.name << "\", \"invariant\": \"" << row.v.invariant << "\"}";
      first = false;
    }
    js << "]}\n";
    if (!md || !js) {
      err << "vfsim stress: cannot write " << out_dir << "\n";
      return 2;
    }
  }
  if (failed) out << table.str();
  out << summary.str();
  return failed > static_cast<std::size_t>(std::max(0, opt.max_failures)) ? 1 : 0;
}

}  // namespace vfsim::world
