#include "vfsim/world/stats.hpp"

#include <cmath>

namespace vfsim::world {

double mean(const std::vector<double>& x) {
  if (x.empty()) return std::nan("");
  double s = 0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

double sample_sd(const std::vector<double>& x) {
  if (x.size() < 2) return std::nan("");
  const double m = mean(x);
  double s = 0;
  for (double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(x.size() - 1));
}

namespace {
// Continued fraction of the regularised incomplete beta (Numerical Recipes, 6.4).
double beta_cf(double a, double b, double x) {
  const double tiny = 1e-300;
  double c = 1, d = 1 - (a + b) * x / (a + 1);
  if (std::fabs(d) < tiny) d = tiny;
  d = 1 / d;
  double h = d;
  for (int m = 1; m <= 300; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((a + m2 - 1) * (a + m2));
    d = 1 + aa * d; if (std::fabs(d) < tiny) d = tiny;
    c = 1 + aa / c; if (std::fabs(c) < tiny) c = tiny;
    d = 1 / d; h *= d * c;
    aa = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1));
    d = 1 + aa * d; if (std::fabs(d) < tiny) d = tiny;
    c = 1 + aa / c; if (std::fabs(c) < tiny) c = tiny;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1) < 1e-14) break;
  }
  return h;
}
double incomplete_beta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log(1 - x));
  if (x < (a + 1) / (a + b + 2)) return front * beta_cf(a, b, x) / a;
  return 1 - front * beta_cf(b, a, 1 - x) / b;
}
}  // namespace

double student_t_cdf(double t, double dof) {
  const double x = dof / (dof + t * t);
  const double tail = 0.5 * incomplete_beta(0.5 * dof, 0.5, x);  // P(T > |t|)
  return t >= 0 ? 1 - tail : tail;
}

TTest two_sample_t(const std::vector<double>& a, const std::vector<double>& b) {
  TTest r;
  const double na = static_cast<double>(a.size()), nb = static_cast<double>(b.size());
  if (a.size() < 2 || b.size() < 2) return r;
  r.dof = na + nb - 2;
  const double sa = sample_sd(a), sb = sample_sd(b);
  const double pooled = ((na - 1) * sa * sa + (nb - 1) * sb * sb) / r.dof;
  const double se = std::sqrt(pooled * (1 / na + 1 / nb));
  const double diff = mean(a) - mean(b);
  if (!(se > 0)) {
    r.t = diff == 0 ? 0 : (diff > 0 ? 1e9 : -1e9);
    r.p_one_sided = diff > 0 ? 0 : (diff < 0 ? 1 : 0.5);
    return r;
  }
  r.t = diff / se;
  r.p_one_sided = 1 - student_t_cdf(r.t, r.dof);
  return r;
}

}  // namespace vfsim::world
