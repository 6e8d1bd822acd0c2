#pragma once
// Stage 2 of the tick: the reference the fixture follows.
//   - Path modes (vision off, or accumulate): the fixture's own closest-point
//     tracker gives p(s_hat) on the path buffer; in accumulate mode this
//     stage appends each new measured point to that buffer.
//   - The paper's vision mode: the latest measurement gives p(s_hat) and
//     delta_p of eqs. (12)-(13), moved to the present by the prediction
//     (VisionPrediction) when that is on.
// Either way the stage gives one Reference per fixture tick; when vision is
// used and stale there is no current reference, and the command gate takes
// the vision safe mode instead.
#include "vf/closest_point.hpp"
#include "vf/path.hpp"
#include "vf/runtime/sensing.hpp"
#include "vf/runtime/vision.hpp"
#include "vf/safety/vision_detector.hpp"
#include "vf/vision_prediction.hpp"

namespace vf::runtime {

// Beyond the paper, VisionMode::Paper only. Both false is the
// paper's scheme: the latest measurement acts as p(s_hat), delta_p as if it
// were current.
struct VisionPrediction {
  // Moves the measurement to the present: the tool's position at capture
  // (PositionHistory) places it, and every tick the closest point of the
  // measured local path (tangent + curvature) to the newest encoder position
  // gives p(s_hat) of eq. (12), at most max_shift_m along the path.
  bool latency_compensation = true;
  // Turns delta_p of eq. (13) ahead by the path's turn over |v| lead_time_s.
  bool curvature_feed_forward = true;
  Real max_shift_m = 2e-3F;   // about 0.1 s of motion at 10 mm/s (latency + one frame + margin)
  // vfsim compare (docs/benchmarks.md): 0.005 s is the best of 0.005 to
  // 0.04 s at 10 mm/s; longer leads turn the tracker's tangent noise into
  // error.
  Real lead_time_s = 0.005F;
  // vf::CurvatureEstimator: the shortest baseline between the measurements
  // differenced, and the weight of each new estimate. vfsim compare at
  // 10 mm/s (frames 0.33 mm apart): 0.3 mm and 0.8 give a mean-error ratio
  // of 0.627, against 0.675 with 0.5 mm and 0.5 and 0.771 with 1 mm and 0.5.
  Real curvature_min_baseline_m = 0.3e-3F;
  Real curvature_smoothing = 0.8F;
  Real max_curvature_per_m = 500.0F;  // a 2 mm radius: tighter is taken as noise
  // How the tracker formed its base-frame point: from the image offset plus
  // the tool position when it sent the point (a tracker that knows only
  // the robot's current position, as host_sim's does), or plus the position
  // at capture. The tracker's capture clock is taken as this node's clock
  // (one clock in the simulator; a real system must synchronise them).
  bool point_uses_position_at_receipt = true;
};

struct ReferenceConfig {
  VisionMode vision_mode = VisionMode::Off;
  Real vision_timeout_s = 0.1F;
  VisionPrediction prediction;
  Real accumulate_spacing_m = 1e-4F;
};

// What the fixture follows at one fixture tick.
struct Reference {
  // true: `measured` is p(s_hat) and delta_p (the paper's vision mode);
  // false: the fixture's own path tracker gives them.
  bool from_vision = false;
  // Vision is used and stale: there is no current reference.
  bool stale = false;
  ClosestPoint measured;
  Real curvature_per_m = 0;  // from successive measurements (vf::CurvatureEstimator)
};

// What the stage saw this tick (telemetry).
struct ReferenceState {
  VisionMeasurement vision;  // the latest measurement, base frame
  Real vision_age_s = 0;
  bool vision_stale = true;
  std::uint32_t path_vertices = 0;
  std::uint32_t path_full_drops = 0;  // accumulate mode: points refused by a full path
};

class ReferenceStage {
 public:
  explicit ReferenceStage(Path& path) : path_(path) {}
  // A new configuration: the prediction's history starts afresh.
  void configure(const ReferenceConfig& config);
  // Changed parameters (vision_timeout_s, accumulate_spacing_m), history kept.
  void update(const ReferenceConfig& config) { config_ = config; }
  const ReferenceConfig& config() const { return config_; }
  bool vision_used() const { return config_.vision_mode != VisionMode::Off; }

  // Every servo tick: the position history, vision staleness (the vision
  // detector decides it), and in accumulate mode the path's growth, written
  // into `state` (the controller's StateRecord: no copy per tick). `state`
  // is the same object at every tick: its vision measurement is copied
  // only when a new one has arrived.
  void observe(std::uint64_t now_us, const SensedState& sensed, safety::VisionDetector& detector,
               safety::FaultLatch& faults, ReferenceState& state);
  // At a fixture tick: the reference for the tool at x_a moving at v.
  Reference at(const Vec3& x_a, const Vec3& v_mps) const;
  // The fixture's own path tracker gives this fixture tick's reference: at()
  // would say neither stale nor from vision (so no Reference need be built).
  bool from_path() const { return config_.vision_mode != VisionMode::Paper && !(vision_used() && vision_stale_); }

  // A tracker measurement the vision detector admitted: converted
  // (VisionInput; `result` says why not), then its point checked against the
  // workspace (latching PathInvalid when outside; never used then). In the
  // paper's mode it becomes the local path the prediction works on. True
  // when it is the new latest measurement.
  bool accept(const VisionSample& m, std::uint64_t now_us, const safety::VisionDetector& detector,
              safety::FaultLatch& faults, MeasurementResult* result);
  VisionInput& input() { return vision_; }
  const VisionInput& input() const { return vision_; }

 private:
  void take_measurement_for_prediction();

  Path& path_;
  ReferenceConfig config_;
  VisionInput vision_;
  bool vision_stale_ = true;            // as of the last observe()
  std::uint32_t vision_copied_ = ~0U;   // VisionInput::changes() at the last copy into the state
  std::uint32_t path_full_drops_ = 0;
  PositionHistory history_;
  CurvatureEstimator curvature_;
  LocalPath local_path_;
  bool local_path_valid_ = false;
};

}  // namespace vf::runtime
