#include "vfsim/world/stats.hpp"

#include <boost/math/distributions/students_t.hpp>

#include <cmath>
#include <cstdlib>
#include <map>
#include <utility>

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

double student_t_cdf(double t, double dof) {
  if (std::isnan(t) || !(dof > 0)) return std::nan("");
  if (std::isinf(t)) return t > 0 ? 1.0 : 0.0;
  return boost::math::cdf(boost::math::students_t_distribution<double>(dof), t);
}

TTest two_sample_t(const std::vector<double>& a, const std::vector<double>& b) {
  TTest r;
  if (a.size() < 2 || b.size() < 2) {
    r.t = r.dof = r.p_one_sided = std::nan("");
    return r;
  }
  const double na = static_cast<double>(a.size()), nb = static_cast<double>(b.size());
  r.dof = na + nb - 2;
  const double sa = sample_sd(a), sb = sample_sd(b);
  const double pooled = ((na - 1) * sa * sa + (nb - 1) * sb * sb) / r.dof;
  const double se = std::sqrt(pooled * (1 / na + 1 / nb));
  const double diff = mean(a) - mean(b);
  if (!(se > 0)) {
    // No spread: the difference is certain, or there is none.
    r.t = diff == 0 ? 0 : (diff > 0 ? INFINITY : -INFINITY);
    r.p_one_sided = diff > 0 ? 0 : (diff < 0 ? 1 : 0.5);
    return r;
  }
  r.t = diff / se;
  // P(T >= t) as the upper tail, accurate where 1 - cdf would round to 0.
  r.p_one_sided = boost::math::cdf(boost::math::complement(boost::math::students_t_distribution<double>(r.dof), r.t));
  return r;
}

bool is_time_metric(const std::string& metric) {
  return metric == "time_s" || metric == "avoidance_time_s" || metric == "path_time_s" ||
         metric == "time_after_switch_s";
}

namespace {

// The subjects' averages of `metric` in `c`, over completed runs only when
// `completed_only`; a subject with no such run is left out.
std::vector<double> subject_averages(const ConditionResult& c, const std::string& metric, bool completed_only) {
  std::map<int, std::vector<double>> by_subject;
  for (const RunResult& r : c.runs) {
    const double x = r.metrics.metric(metric);
    if ((completed_only && !r.metrics.completed) || !std::isfinite(x)) continue;
    by_subject[r.subject].push_back(x);
  }
  std::vector<double> out;
  for (const auto& [subject, trials] : by_subject) out.push_back(mean(trials));
  return out;
}

const PaperRow* paper_row(const Scenario& s, const ConditionResult& c, const std::string& metric) {
  for (const PaperRow& r : s.paper) {
    if (r.metrics.count(metric) == 0) continue;
    char* end = nullptr;
    const double v = std::strtod(r.condition.c_str(), &end);
    if (r.condition == c.label || (end != r.condition.c_str() && *end == '\0' && v == c.value)) return &r;
  }
  return nullptr;
}

}  // namespace

std::vector<TTestRow> study_ttests(const Scenario& s, const std::vector<ConditionResult>& conditions) {
  std::vector<TTestRow> rows;
  if (conditions.size() < 2 || s.study.subjects < 2) return rows;
  std::vector<std::string> metrics = {"time_s", "mean_error_px"};
  if (s.task.kind == TaskSpec::Kind::Avoid) metrics.emplace_back("avoidance_time_s");
  for (std::size_t i = 0; i < conditions.size(); ++i)
    for (std::size_t j = i + 1; j < conditions.size(); ++j)
      for (const std::string& metric : metrics) {
        // By default the lower sweep value (more guidance) is expected lower.
        const ConditionResult* lower = &conditions[i];
        const ConditionResult* other = &conditions[j];
        if (other->value < lower->value) std::swap(lower, other);
        const PaperRow* pi = paper_row(s, conditions[i], metric);
        const PaperRow* pj = paper_row(s, conditions[j], metric);
        const bool from_paper = pi != nullptr && pj != nullptr;
        if (from_paper) {
          const double lower_paper = lower == &conditions[i] ? pi->metrics.at(metric) : pj->metrics.at(metric);
          const double other_paper = lower == &conditions[i] ? pj->metrics.at(metric) : pi->metrics.at(metric);
          if (other_paper < lower_paper) std::swap(lower, other);
        }
        const bool completed_only = is_time_metric(metric);
        const TTest tt = two_sample_t(subject_averages(*other, metric, completed_only),
                                      subject_averages(*lower, metric, completed_only));
        TTestRow row;
        row.a = other->label;
        row.b = lower->label;
        row.metric = metric;
        row.t = tt.t;
        row.dof = tt.dof;
        row.p_one_sided = tt.p_one_sided;
        row.completed_only = completed_only;
        row.direction_from_paper = from_paper;
        rows.push_back(row);
      }
  return rows;
}

}  // namespace vfsim::world
