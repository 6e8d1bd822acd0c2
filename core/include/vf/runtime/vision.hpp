#pragma once
// Vision input: the latest tracker measurement, in the base frame, with its
// age. A measurement arrives in image pixels (converted with the camera
// calibration) or directly in the base frame.
#include "vf/config_error.hpp"
#include "vf/types.hpp"
#include "vf/vision_sample.hpp"

namespace vf::runtime {

enum class VisionMode : std::uint8_t {
  Off = 0,
  // The paper's way (II-B1): the measured path point and tangent act
  // directly as p(s_hat) and delta_p of eqs. (12)-(13).
  Paper = 1,
  // Each new measured point is appended to the path buffer (base frame),
  // and the curve fixture follows the accumulated path.
  Accumulate = 2,
};

// Pixels -> base: p = R (metres_per_pixel (u, v, 0)) + offset_m.
struct CameraCalibration {
  Real metres_per_pixel = 0;  // 0: no calibration, pixel measurements are refused
  Mat3 rotation = Mat3::Identity();  // camera -> base
  Vec3 offset_m = Vec3::Zero();
};

ConfigError check(const CameraCalibration& c);

struct VisionMeasurement {
  bool valid = false;             // false until the first accepted measurement
  std::uint32_t sequence = 0;
  std::uint64_t capture_time_us = 0;  // the tracker's clock
  std::uint64_t received_us = 0;      // this node's clock
  Vec3 point_m = Vec3::Zero();    // base frame
  Vec3 tangent = Vec3::Zero();    // unit, base frame
  bool has_half_width = false;
  Real half_width_m = 0;
};

enum class MeasurementResult : std::uint8_t {
  Accepted,
  NotFinite,        // a coordinate, tangent or half-width is not computable (the vision detector's verdict)
  NoTangent,        // the tangent has no length
  NoCalibration,    // pixels without a camera calibration
  BadFrame,         // neither Base nor Pixels
  BadHalfWidth,     // a negative half-width
};

class VisionInput {
 public:
  ConfigError set_calibration(const CameraCalibration& c);
  const CameraCalibration& calibration() const { return calibration_; }

  // Converts and holds a measurement received at now_us.
  // The vision detector has admitted m (every field computable).
  MeasurementResult accept(const VisionSample& m, std::uint64_t now_us);
  const VisionMeasurement& latest() const { return latest_; }
  // Seconds since the latest measurement was received (0 when none).
  Real age_s(std::uint64_t now_us) const;
  // True once per accepted measurement (for accumulation).
  bool take_new() {
    const bool was = new_;
    new_ = false;
    return was;
  }
  void clear() {
    latest_ = VisionMeasurement();
    new_ = false;
    ++changes_;
  }
  // Counts every change of latest() (accept, clear): a copy of latest() is
  // current while this is unchanged.
  std::uint32_t changes() const { return changes_; }

 private:
  CameraCalibration calibration_;
  VisionMeasurement latest_;
  bool new_ = false;
  std::uint32_t changes_ = 0;
};

}  // namespace vf::runtime
