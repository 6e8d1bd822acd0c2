// `vfsim law` on the plane, tube, cone, positioning and task fixtures: the examples run, random plane, tube
// and cone fixtures agree with the paper's equations (as resolved in
// paper-notes, and with the hard-wall rule of docs/fixture-format.md) written
// out again in double, and bad files give errors that name file, line and key.
#include <Eigen/Dense>

#include "law_command.hpp"

#include "support/random.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

using V = Eigen::Vector3d;
using M = Eigen::Matrix3d;

std::string num(double x) {
  std::ostringstream s;
  s.precision(9);
  s << x;
  return s.str();
}

std::string vec(const V& v) { return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]"; }

V to_float(const V& v) { return v.cast<float>().cast<double>(); }

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = std::string(VF_TEST_TMP_DIR) + "/" + name;
  std::ofstream(path) << text;
  return path;
}

struct Rows {
  int code;
  std::string err;
  std::vector<V> v;
};

Rows run_law_rows(const std::string& fixture, const std::vector<std::pair<V, V>>& ticks) {
  std::string csv = "x,y,z,fx,fy,fz\n";
  for (const auto& [x, f] : ticks)
    csv += num(x.x()) + "," + num(x.y()) + "," + num(x.z()) + "," + num(f.x()) + "," + num(f.y()) + "," + num(f.z()) + "\n";
  std::istringstream in(csv);
  std::ostringstream out, err;
  Rows r{vfsim::run_law(fixture, in, "in.csv", out, err), err.str(), {}};
  std::istringstream s(out.str());
  std::string line;
  std::getline(s, line);
  while (std::getline(s, line)) {
    std::istringstream ls(line);
    std::string a, b, c;
    std::getline(ls, a, ',');
    std::getline(ls, b, ',');
    std::getline(ls, c, ',');
    r.v.emplace_back(std::stod(a), std::stod(b), std::stod(c));
  }
  return r;
}

// Eq. (6) with a hard-wall option: outside a hard wall (`outward` != 0) a
// push with u . f < 0 holds still and an outward component is removed.
V law(double c, double c_tau, const V& delta, const V& f, const V& outward = V::Zero()) {
  const V u = delta.norm() > 1e-12 ? V(delta.normalized()) : V::Zero();
  const M D = u * u.transpose();
  V v = c * (D + c_tau * (M::Identity() - D)) * f;
  if (outward.norm() > 0) {
    if (u.dot(f) < 0) return V::Zero();
    if (v.dot(outward) > 0) v -= v.dot(outward) * outward;
  }
  return v;
}

// The admittance, c_tau (hard in half the trials) and k_d of a random trial.
struct LawDraw {
  double c, c_tau, k_d;
};

LawDraw draw_law(vf_test::Rng& rng, int trial) {
  LawDraw d{};
  d.c = rng.uniform(0.001F, 0.02F);
  d.c_tau = trial % 4 < 2 ? 0.0 : static_cast<double>(rng.uniform(0, 1));
  d.k_d = rng.uniform(0, 1000);
  return d;
}

double sgn(double x) { return x > 0 ? 1 : (x < 0 ? -1 : 0); }

}  // namespace

TEST_GROUP(LawFixtures){};

TEST(LawFixtures, testThatNewExamplesRunAndWriteOneRowPerTick) {
  for (const char* name : {"plane", "tube", "cone", "positioning", "task_path_then_target", "task_tubes_then_cone"}) {
    const std::string path = std::string(VF_SOURCE_DIR) + "/host_sim/examples/" + name + ".toml";
    const Rows r = run_law_rows(path, {{V(0.01, 0.02, 0), V(1, 0, 0)}, {V(0.011, 0.02, 0), V(1, 0.2, 0)}});
    STRCMP_EQUAL("", r.err.c_str());
    CHECK_EQUAL(0, r.code);
    CHECK_EQUAL(2U, r.v.size());
  }
}

TEST(LawFixtures, testThatPlaneAgreesWithIndependentOracle) {
  vf_test::Rng rng(301);
  int compared = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const double c = rng.uniform(0.001F, 0.02F);
    const double c_tau = trial % 4 == 0 ? 0.0 : static_cast<double>(rng.uniform(0, 1));
    const double k_d = rng.uniform(0, 1000);
    const V p0 = to_float(V(rng.uniform(-0.01F, 0.01F), rng.uniform(-0.01F, 0.01F), rng.uniform(-0.01F, 0.01F)));
    const V nu_raw = to_float(V(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)));
    const std::string file = write_temp("plane.toml", "[admittance]\nc = " + num(c) + "\nc_tau = " + num(c_tau) +
                                                          "\n[fixture]\nkind = \"plane\"\nk_d = " + num(k_d) +
                                                          "\npoint = " + vec(p0) + "\nnormal = " + vec(nu_raw) + "\n");
    std::vector<std::pair<V, V>> ticks;
    for (int t = 0; t < 50; ++t) {
      ticks.emplace_back(to_float(V(rng.uniform(-0.03F, 0.03F), rng.uniform(-0.03F, 0.03F), rng.uniform(-0.03F, 0.03F))),
                         to_float(V(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5))));
    }
    const Rows r = run_law_rows(file, ticks);
    STRCMP_EQUAL("", r.err.c_str());
    const V nu = nu_raw.normalized();
    for (std::size_t t = 0; t < ticks.size(); ++t) {
      const V& x = ticks[t].first;
      const V& f = ticks[t].second;
      // (P1): delta = [u_f + k_d e, nu x u_f], D the projector onto its span.
      const V e = nu * nu.dot(p0 - x);
      const V u_f = (f - nu * nu.dot(f)).normalized();
      Eigen::Matrix<double, 3, 2> d;
      d.col(0) = u_f + k_d * e;
      d.col(1) = nu.cross(u_f);
      const M D = d * (d.transpose() * d).inverse() * d.transpose();  // eq. (3)
      const V want = c * (D + c_tau * (M::Identity() - D)) * f;
      CHECK_TRUE((r.v[t] - want).norm() <= 1e-4 * want.norm() + 1e-9);
      ++compared;
    }
  }
  CHECK_EQUAL(20 * 50, compared);
}

TEST(LawFixtures, testThatTubeAgreesWithIndependentOracle) {
  vf_test::Rng rng(302);
  int compared = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const LawDraw law_draw = draw_law(rng, trial);
    const double c = law_draw.c, c_tau = law_draw.c_tau, k_d = law_draw.k_d;
    const double radius = to_float(V(rng.uniform(0.001F, 0.004F), 0, 0)).x();
    const double eps = to_float(V(radius * static_cast<double>(rng.uniform(0.1F, 1)), 0, 0)).x();
    const int n = 1 + trial % 3;
    const bool literal = trial % 2 == 1;  // hard_wall = false: eq. (6) as printed
    // A straight axis: its closest point is unambiguous.
    const V a = to_float(V(rng.uniform(-0.05F, -0.03F), rng.uniform(-0.01F, 0.01F), 0));
    const V b = to_float(V(rng.uniform(0.03F, 0.05F), rng.uniform(-0.01F, 0.01F), rng.uniform(-0.01F, 0.01F)));
    const std::string file = write_temp(
        "tube.toml", "[admittance]\nc = " + num(c) + "\nc_tau = " + num(c_tau) + "\n[fixture]\nkind = \"tube\"\nk_d = " +
                         num(k_d) + "\nradius = " + num(radius) + "\nepsilon = " + num(eps) + "\nn = " +
                         std::to_string(n) + (literal ? "\nhard_wall = false" : "") + "\npoints = [" + vec(a) +
                         ", " + vec(b) + "]\n");
    std::vector<std::pair<V, V>> ticks;
    const V axis = (b - a).normalized();
    for (int t = 0; t < 50; ++t) {
      const V w(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
      const V across = (w - axis * axis.dot(w)).normalized();
      const double s = rng.uniform(0.2F, 0.8F);
      const double dist = radius * static_cast<double>(rng.uniform(0, 1.6F));
      ticks.emplace_back(to_float(a + s * (b - a) + dist * across),
                         to_float(V(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5))));
    }
    const Rows r = run_law_rows(file, ticks);
    STRCMP_EQUAL("", r.err.c_str());
    for (std::size_t t = 0; t < ticks.size(); ++t) {
      const V& x = ticks[t].first;
      const V& f = ticks[t].second;
      const V p = a + axis * axis.dot(x - a);
      const V e = p - x;  // eq. (12)
      const double en = e.norm();
      double c_tu = 1;    // eq. (19)
      if (en > radius) c_tu = c_tau;
      else if (en > radius - eps && e.dot(f) < 0) c_tu = c_tau - std::pow((radius - en) / eps, n) * (c_tau - 1);
      const V e_t = en > radius ? V(e / en * (en - radius)) : V::Zero();  // eq. (21)
      const V delta = sgn(f.dot(axis)) * axis + k_d * e_t;               // eq. (20)
      const bool hard_outside = !literal && c_tau == 0 && en > radius;
      const V want = law(c, c_tu, delta, f, hard_outside ? V(-e / en) : V::Zero());
      // Near the band's edges float rounding may pick the other branch.
      const bool edge = std::fabs(en - radius) < 1e-7 || std::fabs(en - (radius - eps)) < 1e-7;
      if (!edge) CHECK_TRUE((r.v[t] - want).norm() <= 1e-4 * c * f.norm() + 1e-9);
      ++compared;
    }
  }
  CHECK_EQUAL(20 * 50, compared);
}

TEST(LawFixtures, testThatConeAgreesWithIndependentOracle) {
  vf_test::Rng rng(303);
  int compared = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const LawDraw law_draw = draw_law(rng, trial);
    const double c = law_draw.c, c_tau = law_draw.c_tau, k_d = law_draw.k_d;
    const double alpha = to_float(V(rng.uniform(3, 40), 0, 0)).x();
    const double eps = to_float(V(rng.uniform(0.0002F, 0.002F), 0, 0)).x();
    const int n = 1 + trial % 3;
    const bool literal = trial % 2 == 1;
    const V x_s = to_float(V(rng.uniform(0.03F, 0.05F), rng.uniform(-0.01F, 0.01F), rng.uniform(-0.01F, 0.01F)));
    const V x_t = to_float(V(rng.uniform(-0.05F, -0.03F), rng.uniform(-0.01F, 0.01F), 0));
    const std::string file = write_temp(
        "cone.toml", "[admittance]\nc = " + num(c) + "\nc_tau = " + num(c_tau) + "\n[fixture]\nkind = \"cone\"\nk_d = " +
                         num(k_d) + "\nalpha_deg = " + num(alpha) + "\nepsilon = " + num(eps) + "\nn = " +
                         std::to_string(n) + (literal ? "\nhard_wall = false" : "") + "\nstart = " + vec(x_s) +
                         "\ntarget = " + vec(x_t) + "\n");
    const V a = (x_t - x_s).normalized();  // eq. (22)
    const double tan_alpha = std::tan(alpha * M_PI / 180);
    std::vector<std::pair<V, V>> ticks;
    for (int t = 0; t < 50; ++t) {
      const V w(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
      const V across = (w - a * a.dot(w)).normalized();
      // Stations away from the tip region, so the cone law applies.
      const double along = (x_t - x_s).norm() * static_cast<double>(rng.uniform(0.3F, 1.0F));
      const double wall = tan_alpha * along;
      const double dist = wall * static_cast<double>(rng.uniform(0.5F, 1.5F));
      ticks.emplace_back(to_float(x_t - along * a + dist * across),
                         to_float(V(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5))));
    }
    const Rows r = run_law_rows(file, ticks);
    STRCMP_EQUAL("", r.err.c_str());
    for (std::size_t t = 0; t < ticks.size(); ++t) {
      const V& x = ticks[t].first;
      const V& f = ticks[t].second;
      const V delta_t = x_t - x;
      const V n_perp = (M::Identity() - a * a.transpose()) * delta_t;  // eq. (23)
      const V n_par = a * a.transpose() * delta_t;                     // eq. (24)
      const double cone = tan_alpha * n_par.norm();                    // eq. (25)
      const double np = n_perp.norm();
      const bool inside = np <= cone;                                  // eq. (26)
      const V eta = delta_t.cross(n_perp.cross(delta_t));              // eq. (27)
      double c_co = 1;                                                 // eq. (28), Resolved
      if (!inside) c_co = c_tau;
      else if (np > cone - eps && f.dot(eta) < 0) c_co = c_tau - std::pow((cone - np) / eps, n) * (c_tau - 1);
      const V e_co = inside ? V::Zero() : V(n_perp * (np - cone) / np);  // eq. (30)
      const V delta = sgn(f.dot(delta_t)) * delta_t + k_d * e_co;        // eq. (29)
      V outward = V::Zero();
      if (!literal && c_tau == 0 && !inside) outward = (-n_perp / np + tan_alpha * sgn(a.dot(delta_t)) * a).normalized();
      const V want = law(c, c_co, delta, f, outward);
      const bool edge = std::fabs(np - cone) < 1e-6 || std::fabs(np - (cone - eps)) < 1e-6;
      if (!edge) CHECK_TRUE((r.v[t] - want).norm() <= 1e-3 * c * f.norm() + 1e-9);
      ++compared;
    }
  }
  CHECK_EQUAL(20 * 50, compared);
}

TEST(LawFixtures, testThatBadFixtureFilesNameFileLineAndKey) {
  const std::string head = "[admittance]\nc = 0.005\nc_tau = 0.0\n";
  struct Case {
    const char* body;
    const char* expect;
  };
  const Case cases[] = {
      {"[fixture]\nkind = \"tube\"\nk_d = 1\nradius = 0.001\nepsilon = 0.002\npoints = [[0, 0], [1, 0]]\n",
       "tube.toml:8: [fixture].epsilon: must not exceed radius"},
      {"[fixture]\nkind = \"cone\"\nk_d = 1\nstart = [0, 0]\ntarget = [0, 0]\nalpha_deg = 8\nepsilon = 0.001\n",
       "tube.toml:7: [fixture].start: must differ from target"},
      {"[fixture]\nkind = \"cone\"\nk_d = 1\nstart = [1, 0]\ntarget = [0, 0]\nalpha_deg = 95\nepsilon = 0.001\n",
       "tube.toml:9: [fixture].alpha_deg: value 95 is out of range (0, 90)"},
      {"[fixture]\nkind = \"tube\"\nk_d = 1\nradius = 0.001\nepsilon = 0.0002\nn = 2.5\npoints = [[0, 0], [1, 0]]\n",
       "tube.toml:9: [fixture].n: expected an integer"},
      {"[fixture]\nkind = \"target\"\ntarget = [0, 0]\n[fixture.positioning]\nscheme = \"snap\"\n",
       "tube.toml:8: [fixture].positioning.scheme: unknown scheme \"snap\""},
      {"[fixture]\nkind = \"target\"\ntarget = [0, 0]\n[fixture.positioning]\nslow_inside_sphere = \"no\"\n",
       "tube.toml:8: [fixture].positioning.slow_inside_sphere: expected true or false, got a string"},
      {"[fixture]\nkind = \"task\"\npoints = [[0, 0], [1, 0]]\n[[task.segment]]\nkind = \"curve\"\nk_d = 1\n"
       "[[task.segment]]\nkind = \"target\"\ntarget = [1, 0]\n",
       "tube.toml:7: [[task.segment]] #0.switch: only the last segment may never switch"},
      {"[fixture]\nkind = \"task\"\npoints = [[0, 0], [1, 0]]\n[[task.segment]]\nkind = \"tube\"\nk_d = 1\n"
       "radius = 0.001\nepsilon = 0.0002\nswitch = \"sphere\"\nswitch_radius = 0.0005\n[[task.segment]]\n"
       "kind = \"cone\"\ntarget = [1, 0]\nfrom_tube = true\nk_d = 1\n",
       "tube.toml:17: [[task.segment]] #1.from_tube: needs the switch radius mu"},
      {"[fixture]\nkind = \"task\"\n[[task.segment]]\nkind = \"curve\"\nk_d = 1\nradius = 3\n",
       "tube.toml:9: [[task.segment]] #0.radius: unknown key for a curve segment"},
  };
  for (const Case& k : cases) {
    const std::string file = write_temp("tube.toml", head + k.body);
    const Rows r = run_law_rows(file, {{V(0, 0, 0), V(1, 0, 0)}});
    CHECK_EQUAL(2, r.code);
    if (r.err.find(k.expect) == std::string::npos) std::printf("got: %s\nwant: %s\n", r.err.c_str(), k.expect);
    CHECK_TRUE(r.err.find(k.expect) != std::string::npos);
    CHECK_EQUAL(0U, r.v.size());
  }
}
