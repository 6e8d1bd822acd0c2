#pragma once
// No silent stall: a task that makes no progress says so.
//
// ProgressMonitor watches one number that grows as a task gets done and
// reports `stalled` once it has not grown by at least `min_progress_m`
// within `stall_time_s`. It is a notice, not a fault: the command is
// untouched, and the notice clears as soon as progress resumes (or the task
// is done). One comparison per tick, no loop; stall_time_s = 0 turns it off.
//
// The number (measure()) is the task's own measure of progress:
// - on a stored path (curve, tube, and their task segments): s_hat, the arc
//   length of the closest point;
// - toward a target (target, cone, fine positioning): minus the distance to
//   the active target;
// - otherwise (the vision path, whose arc length the runtime does not know;
//   plane; no fixture): the distance moved along the preferred direction,
//   the integral of |v . u| dt with the sensed velocity.
#include "vf/fixture.hpp"

namespace vf {

struct ProgressMonitorConfig {
  Real stall_time_s = 0;          // 0: off
  Real min_progress_m = 0.5e-3F;  // smaller gains do not count as progress
};

class ProgressMonitor {
 public:
  explicit ProgressMonitor(const ProgressMonitorConfig& config = ProgressMonitorConfig()) : config_(config) {}

  // One tick of `period_s` with the current measure of progress (m). A
  // non-finite measure is ignored (it neither progresses nor stalls);
  // `done` (the target reached) is never a stall.
  bool update(Real progress_m, Real period_s, bool done = false);
  void reset();

  // The measure of progress for this tick's fixture output (see above).
  // `path_known`: s_hat is the arc length of a stored path (false in the
  // paper's vision mode, where the reference is the latest measurement).
  Real measure(const FixtureConfig& config, const FixtureOutput& out, const Vec3& x_a, const Vec3& v_mps,
               bool path_known, Real period_s);

  bool stalled() const { return stalled_; }
  Real idle_s() const { return idle_s_; }  // time since the last progress, s
  std::uint32_t stall_count() const { return stall_count_; }  // stalls begun since reset

 private:
  ProgressMonitorConfig config_;
  bool started_ = false;
  Real best_m_ = 0;  // the measure at the last counted progress
  Real idle_s_ = 0;
  bool stalled_ = false;
  std::uint32_t stall_count_ = 0;
  Real along_m_ = 0;  // the integral of |v . u| dt
  std::uint8_t measure_kind_ = 0xFF;  // 0 path, 1 target, 2 along the direction; 0xFF none yet
  std::uint8_t measure_segment_ = 0;
};

}  // namespace vf
