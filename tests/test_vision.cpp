// Vision input: a tracker measurement in pixels (with the camera
// calibration: metres per pixel, rotation and offset to the base frame) or in
// the base frame, held with its age; bad measurements are refused.
#include "vf/runtime/vision.hpp"

#include <limits>

#include <CppUTest/TestHarness.h>

using vf::Real;
using vf::Vec3;
using namespace vf::runtime;
namespace p = vf::protocol;

namespace {

p::TrackerMeasurement pixels(float u, float v, float du, float dv) {
  p::TrackerMeasurement m;
  m.frame = static_cast<std::uint8_t>(p::MeasurementFrame::Pixels);
  m.point[0] = u;
  m.point[1] = v;
  m.tangent[0] = du;
  m.tangent[1] = dv;
  return m;
}

}  // namespace

TEST_GROUP(Vision){};

TEST(Vision, testThatPixelsBecomeBaseFrameWithTheCameraCalibration) {
  VisionInput vision;
  CameraCalibration cal;
  cal.metres_per_pixel = 6.6e-5F;  // the paper's 0.066 mm pixel footprint
  // Camera looking down, rotated 90 degrees about z: image u -> base y, v -> -x.
  cal.rotation << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  cal.offset_m = Vec3(0.01F, -0.02F, 0.2F);
  CHECK_TRUE(vision.set_calibration(cal).ok());
  p::TrackerMeasurement m = pixels(100, 50, 3, 4);
  m.flags = p::kHasHalfWidth;
  m.half_width = 25.8F;
  m.sequence = 9;
  m.capture_time_us = 123;
  CHECK_TRUE(vision.accept(m, 5000) == MeasurementResult::Accepted);
  const VisionMeasurement& v = vision.latest();
  DOUBLES_EQUAL(0.01 - 50 * 6.6e-5, static_cast<double>(v.point_m.x()), 1e-8);
  DOUBLES_EQUAL(-0.02 + 100 * 6.6e-5, static_cast<double>(v.point_m.y()), 1e-8);
  DOUBLES_EQUAL(0.2, static_cast<double>(v.point_m.z()), 1e-8);
  DOUBLES_EQUAL(-0.8, static_cast<double>(v.tangent.x()), 1e-6);  // unit((-4, 3, 0))
  DOUBLES_EQUAL(0.6, static_cast<double>(v.tangent.y()), 1e-6);
  CHECK_TRUE(v.has_half_width);
  DOUBLES_EQUAL(25.8 * 6.6e-5, static_cast<double>(v.half_width_m), 1e-9);
  CHECK_EQUAL(9U, v.sequence);
  CHECK_EQUAL(123U, v.capture_time_us);
  DOUBLES_EQUAL(0.0, static_cast<double>(vision.age_s(5000)), 1e-9);
  DOUBLES_EQUAL(0.033, static_cast<double>(vision.age_s(38000)), 1e-7);
  CHECK_TRUE(vision.take_new());
  CHECK_FALSE(vision.take_new());
}

TEST(Vision, testThatBaseFrameMeasurementsPassThroughWithAUnitTangent) {
  VisionInput vision;
  p::TrackerMeasurement m;
  m.point[0] = 0.05F;
  m.tangent[1] = 2;
  CHECK_TRUE(vision.accept(m, 0) == MeasurementResult::Accepted);
  DOUBLES_EQUAL(0.05, static_cast<double>(vision.latest().point_m.x()), 1e-9);
  DOUBLES_EQUAL(1.0, static_cast<double>(vision.latest().tangent.y()), 1e-7);
  CHECK_FALSE(vision.latest().has_half_width);
}

TEST(Vision, testThatBadMeasurementsAreRefusedAndTheLastGoodOneKept) {
  VisionInput vision;
  p::TrackerMeasurement good;
  good.sequence = 1;
  good.tangent[0] = 1;
  CHECK_TRUE(vision.accept(good, 0) == MeasurementResult::Accepted);
  CHECK_TRUE(vision.accept(pixels(1, 2, 1, 0), 1) == MeasurementResult::NoCalibration);
  p::TrackerMeasurement m = good;
  m.sequence = 2;
  m.tangent[0] = 0;
  CHECK_TRUE(vision.accept(m, 2) == MeasurementResult::NoTangent);
  m = good;
  m.point[2] = std::numeric_limits<float>::quiet_NaN();
  CHECK_TRUE(vision.accept(m, 3) == MeasurementResult::NotFinite);
  m = good;
  m.flags = p::kHasHalfWidth;
  m.half_width = -1;
  CHECK_TRUE(vision.accept(m, 4) == MeasurementResult::BadHalfWidth);
  m = good;
  m.frame = 7;
  CHECK_TRUE(vision.accept(m, 5) == MeasurementResult::BadFrame);
  CHECK_EQUAL(1U, vision.latest().sequence);
  CameraCalibration bad;
  bad.metres_per_pixel = 1e-4F;
  bad.rotation(0, 0) = -1;  // a reflection, not a rotation
  STRCMP_EQUAL("camera.rotation", vision.set_calibration(bad).field);
}
