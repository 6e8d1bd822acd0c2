#pragma once
// The statistics of Tables II and IV: two-sample Student t-tests on the
// subjects' averages (pooled variance, n1 + n2 - 2 degrees of freedom: 14 for
// 8 + 8 subjects) with one-sided p-values.
#include <vector>

namespace vfsim::world {

// NaN for no samples (sample_sd: fewer than two).
double mean(const std::vector<double>& x);
double sample_sd(const std::vector<double>& x);

struct TTest {
  double t = 0;    // positive when mean(a) > mean(b)
  double dof = 0;
  double p_one_sided = 1;  // P(T >= t) under H0
};
TTest two_sample_t(const std::vector<double>& a, const std::vector<double>& b);

// P(T <= t) for Student's t with `dof` degrees of freedom.
double student_t_cdf(double t, double dof);

}  // namespace vfsim::world
