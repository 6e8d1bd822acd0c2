// `vfsim law`: the shipped examples, an independent double-precision oracle of
// eqs. (6), (7), (9)-(13), (31)-(32) on random fixtures, and bad input.
#include "law_command.hpp"

#include "support/random.hpp"

#include <CppUTest/TestHarness.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

using V = Eigen::Vector3d;

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = std::string(VF_TEST_TMP_DIR) + "/" + name;
  std::ofstream(path) << text;
  return path;
}

struct LawRun {
  int code;
  std::string out;
  std::string err;
};

LawRun run_law_text(const std::string& fixture, const std::string& csv) {
  std::istringstream in(csv);
  std::ostringstream out, err;
  const int code = vfsim::run_law(fixture, in, "in.csv", out, err);
  return {code, out.str(), err.str()};
}

std::vector<std::vector<std::string>> rows_of(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream s(text);
  std::string line;
  std::getline(s, line);  // header
  while (std::getline(s, line)) {
    std::vector<std::string> f;
    std::string cell;
    std::istringstream ls(line);
    while (std::getline(ls, cell, ',')) f.push_back(cell);
    rows.push_back(f);
  }
  return rows;
}

// The oracle: the paper's equations written out again, in double.
V oracle_admittance(double c, double c_tau, const V& delta, const V& f) {
  const double n = delta.norm();
  const V u = n > 1e-12 ? V(delta / n) : V::Zero();
  const V fd = u * u.dot(f);
  return c * (fd + c_tau * (f - fd));
}

V oracle_scale(const V& v0, double s1, double s2, double kappa, double v_max) {
  const double speed = v0.norm();
  const double k_f = speed <= kappa ? s1 : s1 * (1 + s2 * (speed - kappa));
  V v = k_f * v0;
  if (v.norm() > v_max) v *= v_max / v.norm();
  return v;
}

V oracle_curve(const std::vector<V>& pts, const V& x, const V& f, double c, double c_tau,
               double k_d) {
  double best = 1e300;
  V p_hat = pts[0], tangent = V::Zero();
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const V d = pts[i + 1] - pts[i];
    double t = (x - pts[i]).dot(d) / d.squaredNorm();
    t = t < 0 ? 0 : (t > 1 ? 1 : t);
    const V q = pts[i] + t * d;
    if ((x - q).norm() < best) {
      best = (x - q).norm();
      p_hat = q;
      tangent = d.normalized();
    }
  }
  const V e = p_hat - x;
  const double s = f.dot(tangent);
  const double sign = s > 0 ? 1 : (s < 0 ? -1 : 0);
  return oracle_admittance(c, c_tau, sign * tangent + k_d * e, f);
}

std::string num(double x) {
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", x);
  return b;
}

}  // namespace

TEST_GROUP(LawCli){};

TEST(LawCli, testThatExamplesRunAndWriteOneRowPerTick) {
  const char* examples[] = {"none", "target", "curve"};
  for (const char* name : examples) {
    const std::string path = std::string(VF_SOURCE_DIR) + "/host_sim/examples/" + name + ".toml";
    const LawRun r = run_law_text(path, "x,y,z,fx,fy,fz\n0.01,0.02,0,1,0,0\n0.011,0.02,0,1,0.2,0\n0.012,0.021,0,0,-1,0\n");
    STRCMP_EQUAL("", r.err.c_str());
    CHECK_EQUAL(0, r.code);
    CHECK_EQUAL(3U, rows_of(r.out).size());
    CHECK_TRUE(r.out.rfind("v_cmd_x_m_s,v_cmd_y_m_s,v_cmd_z_m_s,c_tau_eff,mode,error_m", 0) == 0);
  }
}

TEST(LawCli, testThatLawAgreesWithIndependentOracleOnRandomFixtures) {
  vf_test::Rng rng(2024);
  int compared = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int kind = trial % 3;  // none, target, curve
    const double c = rng.uniform(0.001F, 0.02F);
    const double c_tau = trial % 4 == 0 ? 0.0 : static_cast<double>(rng.uniform(0, 1));
    const double k_d = rng.uniform(0, 1000);
    const bool scaled = trial % 2 == 0;
    const double s1 = rng.uniform(0.5F, 2), s2 = rng.uniform(0, 100), kappa = rng.uniform(0.001F, 0.005F),
                 v_max = rng.uniform(0.005F, 0.02F);
    std::vector<V> pts;
    std::string toml = "[admittance]\nc = " + num(c) + "\nc_tau = " + num(c_tau) + "\n";
    if (scaled)
      toml += "[scaling]\ns1 = " + num(s1) + "\ns2 = " + num(s2) + "\nkappa = " + num(kappa) +
              "\nv_max = " + num(v_max) + "\n";
    V target(rng.uniform(-0.05F, 0.05F), rng.uniform(-0.05F, 0.05F), rng.uniform(-0.05F, 0.05F));
    if (kind == 0) toml += "[fixture]\nkind = \"none\"\n";
    if (kind == 1) toml += "[fixture]\nkind = \"target\"\ntarget = [" + num(target.x()) + ", " + num(target.y()) + ", " + num(target.z()) + "]\n";
    if (kind == 2) {
      toml += "[fixture]\nkind = \"curve\"\nk_d = " + num(k_d) + "\npoints = [";
      V p(0, 0, 0);
      for (int i = 0; i < 3 + trial; ++i) {
        const float dx = rng.uniform(-0.01F, 0.01F);
        const float dy = rng.uniform(-0.01F, 0.01F);
        const float dz = rng.uniform(-0.01F, 0.01F);
        p += V(dx, dy, dz);
        const V pf = p.cast<float>().cast<double>();
        pts.push_back(pf);
        toml += "[" + num(pf.x()) + ", " + num(pf.y()) + ", " + num(pf.z()) + "],";
      }
      toml += "]\n";
    }
    if (kind == 1) target = target.cast<float>().cast<double>();
    const std::string path = write_temp("oracle.toml", toml);
    std::string csv = "x,y,z,fx,fy,fz\n";
    std::vector<std::pair<V, V>> ticks;
    for (int t = 0; t < 50; ++t) {
      V x, f;
      for (int k = 0; k < 3; ++k) x(k) = static_cast<double>(rng.uniform(-0.06F, 0.06F));
      for (int k = 0; k < 3; ++k) f(k) = static_cast<double>(rng.uniform(-5, 5));
      x = x.cast<float>().cast<double>();
      f = f.cast<float>().cast<double>();
      ticks.emplace_back(x, f);
      csv += num(x.x()) + "," + num(x.y()) + "," + num(x.z()) + "," + num(f.x()) + "," + num(f.y()) + "," + num(f.z()) + "\n";
    }
    const LawRun r = run_law_text(path, csv);
    STRCMP_EQUAL("", r.err.c_str());
    const auto rows = rows_of(r.out);
    CHECK_EQUAL(ticks.size(), rows.size());
    for (std::size_t t = 0; t < ticks.size(); ++t) {
      const V& x = ticks[t].first;
      const V& f = ticks[t].second;
      V v0 = V::Zero();
      if (kind == 0) v0 = c * f;
      if (kind == 1) v0 = oracle_admittance(c, c_tau, target - x, f);
      if (kind == 2) v0 = oracle_curve(pts, x, f, c, c_tau, k_d);
      const V v = scaled ? oracle_scale(v0, s1, s2, kappa, v_max) : v0;
      const V got(std::stod(rows[t][0]), std::stod(rows[t][1]), std::stod(rows[t][2]));
      if (!((got - v).norm() <= 1e-4 * v.norm() + 1e-9)) {
        std::printf("trial %d kind %d tick %zu got %g %g %g want %g %g %g\n", trial, kind, t, got.x(), got.y(), got.z(), v.x(), v.y(), v.z());
      }
      CHECK_TRUE((got - v).norm() <= 1e-4 * v.norm() + 1e-9);
      ++compared;
    }
  }
  CHECK_EQUAL(60 * 50, compared);
}

TEST(LawCli, testThatBadInputGivesClearErrorAndNoRows) {
  const std::string good = std::string(VF_SOURCE_DIR) + "/host_sim/examples/curve.toml";
  struct Case {
    const char* toml;  // nullptr: use the good fixture
    const char* csv;
    const char* expect;  // substring of the message
  };
  const Case cases[] = {
      {nullptr, "x,y,z,fx,fy\n1,2,3,4,5\n", "wrong header"},
      {nullptr, "x,y,z,fx,fy,fz\n1,2,3,4,5\n", "in.csv:2: expected 6 fields, got 5"},
      {nullptr, "x,y,z,fx,fy,fz\n1,2,3,4,abc,6\n", "field fy: \"abc\" is not a number"},
      {nullptr, "x,y,z,fx,fy,fz\n1,2,3,4,5,6\nnan,0,0,0,0,0\n", "in.csv:3: field x: \"nan\" is not finite"},
      {"[admittance]\nc = 0.005\nc_tua = 0.3\n[fixture]\nkind = \"none\"\n", "x,y,z,fx,fy,fz\n", "[admittance].c_tua: unknown key"},
      {"[admittance]\nc = \"fast\"\nc_tau = 0.3\n[fixture]\nkind = \"none\"\n", "x,y,z,fx,fy,fz\n", "[admittance].c: expected a number, got a string"},
      {"[admittance]\nc = 0.005\n[fixture]\nkind = \"none\"\n", "x,y,z,fx,fy,fz\n", "[admittance].c_tau: missing required key"},
      {"[admittance]\nc = 0.005\nc_tau = nan\n[fixture]\nkind = \"none\"\n", "x,y,z,fx,fy,fz\n", "c_tau: must be finite"},
      {"[admittance]\nc = 0.005\nc_tau = 1.5\n[fixture]\nkind = \"none\"\n", "x,y,z,fx,fy,fz\n", "c_tau: value 1.5 is out of range [0, 1]"},
      {"[admittance]\nc = 0.005\nc_tau = 0.5\n[fixture]\nkind = \"curvy\"\n", "x,y,z,fx,fy,fz\n", "unknown fixture kind \"curvy\""},
      {"[admittance]\nc = 0.005\nc_tau = 0.5\n[fixture]\nkind = \"curve\"\nk_d = 1\npoints = [[0,0],[0,0]]\n", "x,y,z,fx,fy,fz\n", "points[1] repeats points[0]"},
      {"[admittance]\nc = 0.005\nc_tau = 0.5\n[fixture]\nkind = \"target\"\ntarget = [0, 0]\nk_d = 3\n", "x,y,z,fx,fy,fz\n", "[fixture].k_d: unknown key"},
      {"[admittance\nc = 0.005\n", "x,y,z,fx,fy,fz\n", "TOML syntax error"},
  };
  int i = 0;
  for (const Case& k : cases) {
    const std::string path = k.toml == nullptr ? good : write_temp("bad" + std::to_string(i++) + ".toml", k.toml);
    const LawRun r = run_law_text(path, k.csv);
    CHECK_EQUAL(2, r.code);
    STRCMP_EQUAL("", r.out.c_str());
    if (r.err.find(k.expect) == std::string::npos) FAIL((std::string("expected \"") + k.expect + "\" in: " + r.err).c_str());
  }
}

TEST(LawCli, testThatTooManyPointsIsRefused) {
  std::string toml = "[admittance]\nc = 0.005\nc_tau = 0.5\n[fixture]\nkind = \"curve\"\nk_d = 1\npoints = [";
  for (int i = 0; i < 1025; ++i) toml += "[" + std::to_string(i) + ", 0],";
  toml += "]\n";
  const LawRun r = run_law_text(write_temp("many.toml", toml), "x,y,z,fx,fy,fz\n");
  CHECK_EQUAL(2, r.code);
  CHECK_TRUE(r.err.find("too many points: 1025 (the capacity is 1024)") != std::string::npos);
}
