// The controller's configuration image (vf/link/config_image.hpp): the
// HIL world sends it so that the firmware runs with exactly the in-process
// configuration.
#include "vf/link/config_image.hpp"

#include "support/random.hpp"

#include <CppUTest/TestHarness.h>

#include <cstring>

namespace {

using vf::runtime::ControllerConfig;
using vf::runtime::decode_config;
using vf::runtime::encode_config;
using vf::runtime::kMaxConfigImage;

// What the field list produces, and the struct it describes on x86-64 and
// on the Cortex-M4F (size_t, and so TaskConfig, differ).
constexpr std::size_t kExpectedImageBytes = 1888;
constexpr std::size_t kExpectedStructBytes64 = 2112;
constexpr std::size_t kExpectedStructBytes32 = 2096;

std::uint8_t g_image[kMaxConfigImage];
std::uint8_t g_again[kMaxConfigImage];

// An image of every field: bytes drawn from {0, 1} keep every enum and bool
// in range while every float, integer and matrix coefficient gets a value
// that no default has.
std::size_t random_image(std::uint64_t seed, std::size_t size) {
  vf_test::Rng rng(seed);
  g_image[0] = vf::runtime::kConfigImageVersion;
  for (std::size_t i = 1; i < size; ++i) g_image[i] = static_cast<std::uint8_t>(rng.next() & 1U);
  return size;
}

}  // namespace

TEST_GROUP(ConfigImage){};

TEST(ConfigImage, testThatTheDefaultConfigurationRoundTripsBitForBit) {
  const ControllerConfig a;
  const std::size_t n = encode_config(a, g_image, sizeof g_image);
  CHECK_TRUE(n > 0);
  ControllerConfig b;
  b.rate_hz = 123;
  CHECK_TRUE(decode_config(g_image, n, b));
  CHECK_EQUAL(n, encode_config(b, g_again, sizeof g_again));
  MEMCMP_EQUAL(g_image, g_again, n);
}

TEST(ConfigImage, testThatEveryFieldOfTheListSurvivesTheRoundTrip) {
  const std::size_t n = encode_config(ControllerConfig{}, g_again, sizeof g_again);
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    random_image(seed, n);
    ControllerConfig c;
    CHECK_TRUE(decode_config(g_image, n, c));
    CHECK_EQUAL(n, encode_config(c, g_again, sizeof g_again));
    MEMCMP_EQUAL(g_image, g_again, n);
  }
}

TEST(ConfigImage, testThatChosenFieldsArriveWithTheirValues) {
  ControllerConfig a;
  a.rate_hz = 2000;
  a.sensing.axis[2].sign = -1;
  a.sensing.axis[1].offset_counts = -5'000'000'000LL;
  a.sensing.calibration(5, 7) = 0.25F;
  a.servo.gains.k_v.y() = 1500;
  a.fixture.kind = vf::FixtureKind::Task;
  a.fixture.task.count = 2;
  a.fixture.task.segments[1].kind = vf::FixtureKind::Cone;
  a.fixture.task.segments[1].cone.from_tube = true;
  a.fixture.task.segments[1].positioning.scheme = vf::FineScheme::Acceleration;
  a.fixture.task.segments[1].positioning.slow_inside_sphere = false;
  a.fixture.scaling.v_max = vf::kInfinity;
  a.vision_mode = vf::runtime::VisionMode::Paper;
  a.vision_prediction.latency_compensation = false;
  a.safety.vision_safe_mode = vf::safety::VisionSafeMode::IsotropicSlow;
  a.safety.workspace_max_m.z() = 0.05F;
  a.telemetry_decimation = 7;
  const std::size_t n = encode_config(a, g_image, sizeof g_image);
  ControllerConfig b;
  CHECK_TRUE(decode_config(g_image, n, b));
  CHECK_EQUAL(2000.0F, b.rate_hz);
  CHECK_EQUAL(-1, b.sensing.axis[2].sign);
  CHECK_EQUAL(-5'000'000'000LL, b.sensing.axis[1].offset_counts);
  CHECK_EQUAL(0.25F, b.sensing.calibration(5, 7));
  CHECK_EQUAL(1500.0F, b.servo.gains.k_v.y());
  CHECK_TRUE(b.fixture.kind == vf::FixtureKind::Task);
  CHECK_EQUAL(2U, b.fixture.task.count);
  CHECK_TRUE(b.fixture.task.segments[1].kind == vf::FixtureKind::Cone);
  CHECK_TRUE(b.fixture.task.segments[1].cone.from_tube);
  CHECK_TRUE(b.fixture.task.segments[1].positioning.scheme == vf::FineScheme::Acceleration);
  CHECK_FALSE(b.fixture.task.segments[1].positioning.slow_inside_sphere);
  CHECK_EQUAL(vf::kInfinity, b.fixture.scaling.v_max);
  CHECK_TRUE(b.vision_mode == vf::runtime::VisionMode::Paper);
  CHECK_FALSE(b.vision_prediction.latency_compensation);
  CHECK_TRUE(b.safety.vision_safe_mode == vf::safety::VisionSafeMode::IsotropicSlow);
  CHECK_EQUAL(0.05F, b.safety.workspace_max_m.z());
  CHECK_EQUAL(7U, b.telemetry_decimation);
}

TEST(ConfigImage, testThatABadImageIsRefusedAndLeavesTheConfigurationAlone) {
  const std::size_t n = encode_config(ControllerConfig{}, g_image, sizeof g_image);
  ControllerConfig c;
  c.rate_hz = 321;
  CHECK_FALSE(decode_config(g_image, n - 1, c));  // cut short
  std::memcpy(g_again, g_image, n);
  g_again[n] = 0;
  CHECK_FALSE(decode_config(g_again, n + 1, c));  // a byte too many
  g_again[0] = static_cast<std::uint8_t>(vf::runtime::kConfigImageVersion + 1);
  CHECK_FALSE(decode_config(g_again, n, c));  // another version
  std::memset(g_again + 1, 0xFF, n - 1);
  g_again[0] = vf::runtime::kConfigImageVersion;
  CHECK_FALSE(decode_config(g_again, n, c));  // bools and enums out of range
  CHECK_EQUAL(321.0F, c.rate_hz);
  CHECK_EQUAL(0U, encode_config(ControllerConfig{}, g_again, n - 1));  // no room
}

// The field list in config_image.cpp must name every field. A new field
// almost always changes the struct's size: add it to the list, then update
// the numbers. (A bool that lands in padding would not; the review of
// config_image.cpp is the guard there.)
TEST(ConfigImage, testThatTheFieldListCoversTheWholeConfiguration) {
  const std::size_t n = encode_config(ControllerConfig{}, g_image, sizeof g_image);
  CHECK_EQUAL(kExpectedImageBytes, n);
  CHECK_EQUAL(sizeof(void*) == 8 ? kExpectedStructBytes64 : kExpectedStructBytes32, sizeof(ControllerConfig));
}
