// Vision input: a tracker measurement in pixels (with the camera
// calibration: metres per pixel, rotation and offset to the base frame) or in
// the base frame, held with its age; bad measurements are refused. (A field
// that is not computable is the vision detector's to refuse, before this.)
#include "vf/runtime/vision.hpp"

#include <CppUTest/TestHarness.h>

using vf::Real;
using vf::Vec3;
using namespace vf::runtime;
using vf::SampleFrame;
using vf::VisionSample;

namespace {

VisionSample pixels(float u, float v, float du, float dv) {
  VisionSample m;
  m.frame = SampleFrame::Pixels;
  m.point = Vec3(u, v, 0);
  m.tangent = Vec3(du, dv, 0);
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
  VisionSample m = pixels(100, 50, 3, 4);
  m.has_half_width = true;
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
  VisionSample m;
  m.point.x() = 0.05F;
  m.tangent.y() = 2;
  CHECK_TRUE(vision.accept(m, 0) == MeasurementResult::Accepted);
  DOUBLES_EQUAL(0.05, static_cast<double>(vision.latest().point_m.x()), 1e-9);
  DOUBLES_EQUAL(1.0, static_cast<double>(vision.latest().tangent.y()), 1e-7);
  CHECK_FALSE(vision.latest().has_half_width);
}

TEST(Vision, testThatBadMeasurementsAreRefusedAndTheLastGoodOneKept) {
  VisionInput vision;
  VisionSample good;
  good.sequence = 1;
  good.tangent.x() = 1;
  CHECK_TRUE(vision.accept(good, 0) == MeasurementResult::Accepted);
  CHECK_TRUE(vision.accept(pixels(1, 2, 1, 0), 1) == MeasurementResult::NoCalibration);
  VisionSample m = good;
  m.sequence = 2;
  m.tangent.x() = 0;
  CHECK_TRUE(vision.accept(m, 2) == MeasurementResult::NoTangent);
  m = good;
  m.has_half_width = true;
  m.half_width = -1;
  CHECK_TRUE(vision.accept(m, 4) == MeasurementResult::BadHalfWidth);
  m = good;
  m.frame = SampleFrame::Unknown;
  CHECK_TRUE(vision.accept(m, 5) == MeasurementResult::BadFrame);
  CHECK_EQUAL(1U, vision.latest().sequence);
  CameraCalibration bad;
  bad.metres_per_pixel = 1e-4F;
  bad.rotation(0, 0) = -1;  // a reflection, not a rotation
  STRCMP_EQUAL("camera.rotation", vision.set_calibration(bad).field);
}
