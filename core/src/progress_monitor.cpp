#include "vf/progress_monitor.hpp"

#include <cmath>

namespace vf {

void ProgressMonitor::reset() {
  started_ = false;
  best_m_ = 0;
  idle_s_ = 0;
  stalled_ = false;
  stall_count_ = 0;
  along_m_ = 0;
  measure_kind_ = 0xFF;
  measure_segment_ = 0;
}

bool ProgressMonitor::update(Real progress_m, Real period_s, bool done) {
  if (!(config_.stall_time_s > Real(0)) || !is_finite(progress_m)) return stalled_;
  if (done || !started_ || progress_m >= best_m_ + config_.min_progress_m) {
    started_ = true;
    best_m_ = progress_m;
    idle_s_ = 0;
    stalled_ = false;
    return stalled_;
  }
  idle_s_ += period_s;
  if (!stalled_ && idle_s_ >= config_.stall_time_s) {
    stalled_ = true;
    ++stall_count_;
  }
  return stalled_;
}

Real ProgressMonitor::measure(const FixtureConfig& config, const FixtureOutput& out, const Vec3& x_a,
                              const Vec3& v_mps, bool path_known, Real period_s) {
  const bool on_path = path_known && (out.mode == Mode::Curve || out.mode == Mode::Tube);
  const bool toward_target = out.mode == Mode::Target || out.mode == Mode::Cone || out.mode == Mode::FineFree ||
                             out.mode == Mode::FineHard || out.mode == Mode::SnapVelocity ||
                             out.mode == Mode::SnapAcceleration || out.mode == Mode::Reached;
  // A new kind of measure (or a new task segment) starts afresh: the numbers
  // of two measures do not compare.
  const std::uint8_t kind = on_path ? 0 : (toward_target ? 1 : 2);
  if (kind != measure_kind_ || out.task_segment != measure_segment_) started_ = false;
  measure_kind_ = kind;
  measure_segment_ = out.task_segment;
  if (on_path) return out.s_hat_m;
  if (toward_target) {
    const std::size_t i = out.task_segment < kMaxTaskSegments ? out.task_segment : 0;
    const Vec3& x_t = config.kind == FixtureKind::Task ? config.task.segments[i].target : config.target;
    return -std::sqrt((x_t - x_a).squaredNorm());
  }
  along_m_ += std::fabs(v_mps.dot(out.direction)) * period_s;
  return along_m_;
}

}  // namespace vf
