#pragma once
// The statistics of Tables II and IV: two-sample Student t-tests on the
// subjects' averages (pooled variance, n1 + n2 - 2 degrees of freedom: 14 for
// 8 + 8 subjects) with one-sided p-values; Student's t is Boost.Math's.
#include "vfsim/world/runner.hpp"

#include <vector>

namespace vfsim::world {

// NaN for no samples (sample_sd: fewer than two).
double mean(const std::vector<double>& x);
double sample_sd(const std::vector<double>& x);

struct TTest {
  double t = 0;    // positive when mean(a) > mean(b)
  double dof = 0;
  double p_one_sided = 1;  // P(T >= t) under H0: small when b is lower than a
};
// NaN t and p with fewer than two samples on a side.
TTest two_sample_t(const std::vector<double>& a, const std::vector<double>& b);

// P(T <= t) for Student's t with `dof` degrees of freedom.
double student_t_cdf(double t, double dof);

// The metrics whose value is a time: a run that did not complete has its
// time capped at the scenario's duration, so their tests use completed runs.
bool is_time_metric(const std::string& metric);

// Tables II and IV for a study: every pair of conditions, on the subjects'
// averages of time_s, mean_error_px (and avoidance_time_s for an avoid task).
// Each row tests, one-sided, whether the condition the paper has lower (the
// italic one of Tables II and IV: the lower paper value of the metric, or
// the lower sweep value where the paper has no row for both) is lower: `b`
// is that condition, `a` the other, and t > 0 when mean(a) > mean(b). Time
// metrics average completed runs only (TTestRow::completed_only).
std::vector<TTestRow> study_ttests(const Scenario& s, const std::vector<ConditionResult>& conditions);

}  // namespace vfsim::world
