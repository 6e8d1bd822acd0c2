#include "vf/runtime/reference_stage.hpp"

#include <cmath>

namespace vf::runtime {

void ReferenceStage::configure(const ReferenceConfig& config) {
  config_ = config;
  history_.clear();
  curvature_ = CurvatureEstimator(config.prediction.curvature_min_baseline_m, config.prediction.max_curvature_per_m,
                                  config.prediction.curvature_smoothing);
  local_path_valid_ = false;
}

void ReferenceStage::observe(std::uint64_t now_us, const SensedState& sensed, safety::VisionDetector& detector,
                             safety::FaultLatch& faults, ReferenceState& s) {
  if (config_.vision_mode == VisionMode::Paper) history_.push(now_us, sensed.x_m);
  if (vision_copied_ != vision_.changes()) {
    s.vision = vision_.latest();
    vision_copied_ = vision_.changes();
  }
  s.vision_age_s = vision_.age_s(now_us);
  // Vision in use: the vision detector decides staleness (and latches it).
  // Vision off: only what telemetry reports.
  s.vision_stale = vision_used() ? detector.check_stale(s.vision.valid, s.vision.received_us, now_us,
                                                        config_.vision_timeout_s, faults)
                                 : !s.vision.valid || s.vision_age_s > config_.vision_timeout_s;
  if (config_.vision_mode == VisionMode::Accumulate && vision_.take_new()) {
    const Vec3& p = s.vision.point_m;
    const std::size_t n = path_.size();
    if (n == 0 || (p - path_.vertex(n - 1)).norm() >= config_.accumulate_spacing_m) {
      if (path_.append(p) == PathAppend::Full) ++path_full_drops_;
    }
  }
  vision_stale_ = s.vision_stale;
  s.path_full_drops = path_full_drops_;
  s.path_vertices = static_cast<std::uint32_t>(path_.size());
}

Reference ReferenceStage::at(const Vec3& x_a, const Vec3& v_mps) const {
  Reference r;
  r.from_vision = config_.vision_mode == VisionMode::Paper;
  r.stale = vision_used() && vision_stale_;
  if (!r.from_vision || r.stale) return r;
  const VisionPrediction& vp = config_.prediction;
  ClosestPoint& cp = r.measured;
  cp.point = vision_.latest().point_m;
  cp.tangent = vision_.latest().tangent;
  if ((vp.latency_compensation || vp.curvature_feed_forward) && local_path_valid_) {
    const Real max_shift_m = vp.latency_compensation ? vp.max_shift_m : Real(0);
    const Real lead_m = vp.curvature_feed_forward ? std::sqrt(v_mps.squaredNorm()) * vp.lead_time_s : Real(0);
    const PredictedReference p = predict_reference(local_path_, x_a, max_shift_m, lead_m);
    cp.point = p.point;
    cp.tangent = p.tangent;
  }
  cp.distance_m = (cp.point - x_a).norm();
  cp.valid = true;
  r.curvature_per_m = std::sqrt(curvature_.curvature().squaredNorm());
  return r;
}

bool ReferenceStage::accept(const VisionSample& m, std::uint64_t now_us, const safety::VisionDetector& detector,
                            safety::FaultLatch& faults, MeasurementResult* result) {
  *result = vision_.accept(m, now_us);
  if (*result != MeasurementResult::Accepted) return false;
  if (!detector.check_path_point(vision_.latest().point_m, faults)) {
    vision_.clear();  // outside the workspace: never used
    local_path_valid_ = false;
    return false;
  }
  if (config_.vision_mode == VisionMode::Paper) take_measurement_for_prediction();
  return true;
}

void ReferenceStage::take_measurement_for_prediction() {
  // A new measurement becomes the local path: its point where the path was
  // at capture, its tangent, and the curvature from successive measurements.
  const VisionMeasurement& m = vision_.latest();
  Vec3 point = m.point_m;
  if (config_.prediction.latency_compensation && m.valid) {
    Vec3 x_capture;
    Vec3 x_receipt;
    if (history_.at(m.capture_time_us, &x_capture) && history_.at(m.received_us, &x_receipt)) {
      // The tracker added the position it knew at receipt to an offset it
      // measured at capture: put the offset back on the tool at capture.
      if (config_.prediction.point_uses_position_at_receipt) point += x_capture - x_receipt;
    }
  }
  curvature_.update(point, m.tangent);
  local_path_.point = point;
  local_path_.tangent = m.tangent;
  local_path_.curvature = curvature_.curvature();
  local_path_valid_ = m.valid;
}

}  // namespace vf::runtime
