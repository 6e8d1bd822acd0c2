#include "vf/runtime/vision.hpp"

#include "vf/admittance.hpp"
#include "vf/runtime/rotation.hpp"

namespace vf::runtime {

ConfigError check(const CameraCalibration& c) {
  if (!is_finite(c.metres_per_pixel) || c.metres_per_pixel < 0) {
    return ConfigError::at("camera.metres_per_pixel", "must be finite and >= 0");
  }
  if (!is_rotation(c.rotation)) {
    return ConfigError::at("camera.rotation", "is not a rotation (finite, R'R = I, det R = +1)");
  }
  if (!is_finite(c.offset_m)) return ConfigError::at("camera.offset_m", "must be finite");
  return ConfigError::none();
}

ConfigError VisionInput::set_calibration(const CameraCalibration& c) {
  const ConfigError e = check(c);
  if (e.ok()) calibration_ = c;
  return e;
}

MeasurementResult VisionInput::accept(const VisionSample& m, std::uint64_t now_us) {
  const Vec3& point = m.point;
  const Vec3& tangent = m.tangent;
  const bool has_half_width = m.has_half_width;
  if (has_half_width && m.half_width < 0) return MeasurementResult::BadHalfWidth;
  VisionMeasurement v;
  switch (m.frame) {
    case SampleFrame::Base:
      v.point_m = point;
      v.tangent = unit_or_zero(tangent);
      v.half_width_m = m.half_width;
      break;
    case SampleFrame::Pixels: {
      const Real mpp = calibration_.metres_per_pixel;
      if (mpp <= 0) return MeasurementResult::NoCalibration;
      const Vec3 image_point(point.x() * mpp, point.y() * mpp, 0);
      v.point_m = calibration_.rotation * image_point + calibration_.offset_m;
      v.tangent = unit_or_zero(calibration_.rotation * Vec3(tangent.x(), tangent.y(), 0));
      v.half_width_m = m.half_width * mpp;
      break;
    }
    case SampleFrame::Unknown:
      return MeasurementResult::BadFrame;
  }
  if (v.tangent.isZero()) return MeasurementResult::NoTangent;
  v.valid = true;
  v.sequence = m.sequence;
  v.capture_time_us = m.capture_time_us;
  v.received_us = now_us;
  v.has_half_width = has_half_width;
  if (!has_half_width) v.half_width_m = 0;
  latest_ = v;
  new_ = true;
  ++changes_;
  return MeasurementResult::Accepted;
}

Real VisionInput::age_s(std::uint64_t now_us) const {
  if (!latest_.valid || now_us <= latest_.received_us) return 0;
  return static_cast<Real>(now_us - latest_.received_us) * 1e-6F;
}

}  // namespace vf::runtime
