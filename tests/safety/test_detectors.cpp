// The safety detectors, the fault latch and the command gate on their own,
// time-stepped and table-driven: every fault of the table (docs/safety.md)
// is injected by its row, must latch with its reaction and its tick, must
// stay latched while the data are good again, and must clear only on an
// explicit request with fresh valid data.
#include "vf/protocol/frame.hpp"
#include "vf/runtime/sensing.hpp"
#include "vf/runtime/servo.hpp"
#include "vf/safety/command_gate.hpp"
#include "vf/safety/device_detector.hpp"
#include "vf/safety/link_detector.hpp"
#include "vf/safety/motion_detector.hpp"
#include "vf/safety/vision_detector.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include <CppUTest/TestHarness.h>

using namespace vf::safety;
using vf::Real;
using vf::Vec3;

namespace {

constexpr Real kPeriod = 0.001F;

struct Counters {
  std::uint32_t detections[kFaultCount] = {};
  std::uint32_t clears_requested = 0;
  std::uint32_t clears_refused = 0;
  std::uint32_t measurements_refused = 0;
  std::uint32_t sequence_lost = 0;
  std::uint32_t bad_frames = 0;
};

// Every detector, the latch and the command gate, called in the order of the
// controller's tick (vf/runtime/controller.cpp).
struct Detectors {
  FaultLatch latch;
  DeviceDetector devices;
  MotionDetector motion;
  VisionDetector vision;
  LinkDetector link;
  CommandGate gate;
  bool driving = false;

  vf::ConfigError configure(const SafetyConfig& c, Real period_s) {
    const vf::ConfigError e = check(c);
    if (!e.ok()) return e;
    latch.configure(c.vision_safe_mode);
    devices.configure(c, period_s);
    motion.configure(c, period_s);
    vision.configure(c, period_s);
    link.configure(c);
    gate.configure(c, period_s);
    return e;
  }
  void check_link(const vf::protocol::DecoderCounters& d, std::uint64_t now_us) {
    link.check(d.dropped(), d.frames_ok, now_us, driving, latch);
  }
  void begin_tick(std::uint32_t tick, std::uint64_t now_us, bool is_driving) {
    driving = is_driving;
    latch.begin_tick(tick);
    devices.check_timing(now_us, is_driving, latch);
    if (!is_driving) {
      gate.at_rest();
      motion.at_rest();
    }
  }
  void check_devices(std::uint8_t encoder_status, const std::int32_t (&codes)[8], std::uint8_t channels,
                     std::uint8_t force_status, bool is_driving) {
    devices.check_devices(encoder_status, codes, channels, force_status, is_driving, latch);
  }
  void check_sensed(const vf::runtime::SensedState& s) { motion.check_sensed(s.x_m, s.v_mps, s.f_n, latch); }
  bool check_vision(bool valid, std::uint64_t received_us, std::uint64_t now_us, Real timeout_s) {
    return vision.check_stale(valid, received_us, now_us, timeout_s, latch);
  }
  Vec3 filter_command(const Vec3& v, const Vec3& x, const Vec3& f) { return gate.filter(v, x, f, motion.outside(), latch); }
  void check_servo(const vf::runtime::ServoOutput& out, const Vec3& x) { motion.check_servo(out.duty, out.x_d_m, x, latch); }
  void end_tick() { latch.end_tick(); }
  Admission admit_measurement(const vf::VisionSample& m, std::uint64_t now_us) { return vision.admit(m, now_us, latch); }
  bool check_path_point(const Vec3& p) { return vision.check_path_point(p, latch); }
  void latch_report(Fault f) { latch.report(f); }
  bool request_clear() {
    vision.restart_sequence();
    link.restart();
    return latch.request_clear();
  }
  std::uint32_t latched() const { return latch.latched(); }
  Reaction reaction() const { return latch.reaction(); }
  const FaultRecord& record(Fault f) const { return latch.record(f); }
  std::uint32_t take_new_faults() { return latch.take_new_faults(); }
  Vec3 safe_command(Reaction r, const Vec3& f, Real c, Real v_max) const { return gate.safe_command(r, f, c, v_max); }
  Counters counters() const {
    Counters c;
    for (std::size_t i = 0; i < kFaultCount; ++i) c.detections[i] = latch.counters().detections[i];
    c.clears_requested = latch.counters().clears_requested;
    c.clears_refused = latch.counters().clears_refused;
    c.measurements_refused = vision.counters().measurements_refused;
    c.sequence_lost = vision.counters().sequence_lost;
    c.bad_frames = link.bad_frames();
    return c;
  }
};
constexpr std::uint64_t kPeriodUs = 1000;

// Everything the supervisor sees in one tick; the defaults are good data.
struct Inputs {
  std::uint8_t encoder_status = 0;
  std::int32_t codes[8] = {100, -50, 20, 0, 0, 0, 0, 0};
  std::uint8_t force_status = 0;
  vf::runtime::SensedState sensed;
  Vec3 v_cmd = Vec3::Zero();
  vf::runtime::ServoOutput servo;
  bool vision_used = true;
  bool host_alive = true;  // a valid frame from the host every tick
};

struct Harness {
  Detectors sup;
  SafetyConfig config;
  Inputs in;
  std::uint32_t tick = 0;
  std::uint64_t now_us = 0;
  bool driving = true;
  std::uint64_t vision_received_us = 0;
  std::uint32_t noise = 0;
  vf::protocol::DecoderCounters link;
  bool link_used = false;

  Harness() {
    config.force_code_min = -32768;  // a 16-bit converter
    config.force_code_max = 32767;
    config.force_stuck_s = 0.05F;
    config.host_silence_s = 0.05F;
    CHECK_TRUE(sup.configure(config, kPeriod).ok());
  }
  void reconfigure() { CHECK_TRUE(sup.configure(config, kPeriod).ok()); }

  // One tick with the current inputs. Good data: a fresh vision frame each
  // tick, the force codes dithered by one LSB, the host link alive.
  void step(bool fresh_vision = true, bool dither = true) {
    now_us += kPeriodUs;
    ++tick;
    if (fresh_vision) vision_received_us = now_us;
    if (link_used) {
      if (in.host_alive) ++link.frames_ok;
      sup.check_link(link, now_us);
    }
    sup.begin_tick(tick, now_us, driving);
    std::int32_t codes[8];
    std::memcpy(codes, in.codes, sizeof codes);
    if (dither) codes[0] += static_cast<std::int32_t>(noise++ % 2U);
    sup.check_devices(in.encoder_status, codes, 6, in.force_status, driving);
    sup.check_sensed(in.sensed);
    if (in.vision_used) (void)sup.check_vision(true, vision_received_us, now_us, 0.1F);
    (void)sup.filter_command(in.v_cmd, in.sensed.x_m, in.sensed.f_n);
    sup.check_servo(in.servo, in.sensed.x_m);
    sup.end_tick();
  }
  void good_ticks(int n) {
    in = Inputs();
    for (int i = 0; i < n; ++i) step();
  }
};

vf::VisionSample measurement(std::uint32_t sequence, std::uint64_t capture_us) {
  vf::VisionSample m;
  m.sequence = sequence;
  m.capture_time_us = capture_us;
  m.tangent.x() = 1;
  return m;
}

struct Row {
  Fault fault;
  Reaction reaction;
  void (*inject)(Harness&);
};

// One injector per fault. Each leaves the harness with the fault's cause
// present in the last tick.
const Row kRows[] = {
    {Fault::Encoder, Reaction::Disable, [](Harness& h) { h.in.encoder_status = vf::hal::kEncoderFault; h.step(); }},
    {Fault::ForceSaturated, Reaction::Disable, [](Harness& h) { h.in.codes[2] = 32767 - 3; h.step(); }},
    {Fault::ForceTimeout, Reaction::Disable, [](Harness& h) { h.in.force_status = vf::hal::kForceTimeout; h.step(); }},
    {Fault::NonFinite, Reaction::Disable,
     [](Harness& h) { h.in.sensed.f_n.y() = std::numeric_limits<Real>::quiet_NaN(); h.step(); }},
    {Fault::WatchdogReset, Reaction::Disable, [](Harness& h) { h.sup.latch_report(Fault::WatchdogReset); h.step(); }},
    {Fault::ForceOutOfRange, Reaction::Disable, [](Harness& h) { h.in.codes[4] = 40000; h.step(); }},
    {Fault::ForceStale, Reaction::Disable,
     [](Harness& h) {
       for (int i = 0; i < 60; ++i) h.step(true, false);  // frozen codes for 60 ms > 50 ms
     }},
    {Fault::VisionStale, Reaction::Hold,
     [](Harness& h) {
       for (int i = 0; i < 150; ++i) h.step(false);  // the last frame is 150 ms old
     }},
    {Fault::VisionBadFrames, Reaction::Hold,
     [](Harness& h) {
       h.link.crc_errors += 2;
       h.link.version_errors += 1;
       h.link.unknown_id_errors += 1;  // 4 bad frames at once > bucket of 3
       h.step();
     }},
    {Fault::VisionSequence, Reaction::Hold,
     [](Harness& h) {
       CHECK_TRUE(h.sup.admit_measurement(measurement(10, 100), h.now_us) == Admission::Admitted);
       CHECK_TRUE(h.sup.admit_measurement(measurement(15, 200), h.now_us) == Admission::Admitted);
       h.step();  // 4 frames lost at once > bucket of 3
     }},
    {Fault::VisionTimestamp, Reaction::Hold,
     [](Harness& h) {
       CHECK_TRUE(h.sup.admit_measurement(measurement(1, 5000), h.now_us) == Admission::Admitted);
       CHECK_TRUE(h.sup.admit_measurement(measurement(2, 4000), h.now_us) == Admission::TimeBackwards);
       h.step();
     }},
    {Fault::PathInvalid, Reaction::Hold,
     [](Harness& h) {
       CHECK_FALSE(h.sup.check_path_point(Vec3(0.0F, 0.25F, 0.0F)));
       h.step();
     }},
    {Fault::EncoderJump, Reaction::Disable,
     [](Harness& h) { h.in.sensed.x_m.x() = 0.001F; h.step(); }},  // 1 mm in 1 ms = 1 m/s > 0.1 m/s
    {Fault::FollowingError, Reaction::Disable,
     [](Harness& h) {
       for (int i = 0; i < 25; ++i) {
         h.in.servo.x_d_m = Vec3(0, 0, 0.0015F);  // 1.5 mm > 1 mm for 25 ms > 20 ms
         h.step();
       }
     }},
    {Fault::LoopOverrun, Reaction::Disable, [](Harness& h) { h.now_us += 1000; h.step(); }},  // 2 ms period
    {Fault::ClockBackwards, Reaction::Disable, [](Harness& h) { h.now_us -= 5000; h.step(); }},
    {Fault::WorkspaceExit, Reaction::Hold,
     [](Harness& h) {
       // A small box, so the tool leaves it without an encoder jump.
       h.config.workspace_max_m.x() = 0.00005F;
       h.reconfigure();
       h.step();
       h.in.sensed.x_m.x() = 0.00008F;
       h.step();
     }},
    {Fault::VelocityLimit, Reaction::Hold, [](Harness& h) { h.in.v_cmd = Vec3(0.03F, 0.03F, 0.03F); h.step(); }},
    {Fault::AccelerationLimit, Reaction::Hold,
     [](Harness& h) { h.in.v_cmd = Vec3(0.04F, 0, 0); h.step(); }},  // 40 m/s^2 in one tick
    {Fault::HostSilence, Reaction::Hold,
     [](Harness& h) {
       h.in.host_alive = false;
       for (int i = 0; i < 60; ++i) h.step();  // no frame for 60 ms > 50 ms
     }},
};
static_assert(sizeof kRows / sizeof kRows[0] == kFaultCount, "one row per fault of the table");

}  // namespace

TEST_GROUP(SafetyDetectors){};

TEST(SafetyDetectors, testThatEveryFaultOfTheTableLatchesWithItsReactionAndStaysLatched) {
  for (std::size_t r = 0; r < kFaultCount; ++r) {
    const Row& row = kRows[r];
    CHECK_EQUAL(r, fault_index(row.fault));  // the table is in order: each fault once
    Harness h;
    h.link_used = true;
    h.good_ticks(20);
    STRCMP_EQUAL("none", reaction_name(h.sup.reaction()));
    CHECK_EQUAL_TEXT(0U, h.sup.latched(), fault_name(r));
    const std::uint32_t before = h.tick;
    row.inject(h);
    CHECK_TEXT((h.sup.latched() & fault_bit(row.fault)) != 0, fault_name(r));
    CHECK_EQUAL_TEXT(static_cast<int>(row.reaction), static_cast<int>(h.sup.reaction()), fault_name(r));
    CHECK_TEXT(h.sup.record(row.fault).tick >= before, fault_name(r));
    CHECK_TEXT(h.sup.record(row.fault).tick <= h.tick, fault_name(r));
    CHECK_TEXT((h.sup.take_new_faults() & fault_bit(row.fault)) != 0, fault_name(r));
    CHECK_TEXT(h.sup.counters().detections[r] >= 1, fault_name(r));
    // Good data again: still latched, never recovers on its own.
    h.good_ticks(200);
    CHECK_TEXT((h.sup.latched() & fault_bit(row.fault)) != 0, fault_name(r));
    // A clear with fresh valid data succeeds.
    CHECK_TEXT(h.sup.request_clear(), fault_name(r));
    CHECK_EQUAL_TEXT(0U, h.sup.latched(), fault_name(r));
    STRCMP_EQUAL("none", reaction_name(h.sup.reaction()));
  }
}

TEST(SafetyDetectors, testThatAClearIsRefusedWhileTheCauseIsStillThere) {
  Harness h;
  h.good_ticks(5);
  h.in.force_status = vf::hal::kForceTimeout;
  h.step();
  h.step();
  CHECK_FALSE(h.sup.request_clear());
  CHECK_EQUAL(fault_bit(Fault::ForceTimeout), h.sup.latched());
  CHECK_EQUAL(1U, h.sup.counters().clears_refused);
  h.good_ticks(1);  // one tick of fresh valid data
  CHECK_TRUE(h.sup.request_clear());
  CHECK_EQUAL(0U, h.sup.latched());
}

TEST(SafetyDetectors, testThatAClearBeforeAnyTickIsRefused) {
  Harness h;
  h.sup.latch_report(Fault::WatchdogReset);
  CHECK_FALSE(h.sup.request_clear());  // no fresh data yet
  h.good_ticks(1);
  CHECK_TRUE(h.sup.request_clear());
}

TEST(SafetyDetectors, testThatTheFirstCauseStaysOnRecord) {
  Harness h;
  h.good_ticks(3);
  h.in.codes[1] = 40000;
  h.step();
  const std::uint32_t first = h.sup.record(Fault::ForceOutOfRange).tick;
  CHECK_EQUAL(1, h.sup.record(Fault::ForceOutOfRange).axis);
  CHECK_EQUAL(40000.0F, h.sup.record(Fault::ForceOutOfRange).value);
  h.in.codes[1] = 0;
  h.in.codes[3] = -40000;
  h.step();
  CHECK_EQUAL(first, h.sup.record(Fault::ForceOutOfRange).tick);
  CHECK_EQUAL(1, h.sup.record(Fault::ForceOutOfRange).axis);
  CHECK_EQUAL(2U, h.sup.counters().detections[fault_index(Fault::ForceOutOfRange)]);
}

TEST(SafetyDetectors, testThatDuplicatesAndOldMeasurementsAreRefusedAndABurstLatches) {
  Harness h;
  h.good_ticks(1);
  using A = Admission;
  CHECK_TRUE(h.sup.admit_measurement(measurement(100, 1000), h.now_us) == A::Admitted);
  CHECK_TRUE(h.sup.admit_measurement(measurement(100, 1000), h.now_us) == A::Duplicate);
  CHECK_TRUE(h.sup.admit_measurement(measurement(99, 900), h.now_us) == A::Old);
  CHECK_TRUE(h.sup.admit_measurement(measurement(101, 2000), h.now_us) == A::Admitted);
  CHECK_EQUAL(0U, h.sup.latched());  // two anomalies: within the bucket
  CHECK_TRUE(h.sup.admit_measurement(measurement(101, 2000), h.now_us) == A::Duplicate);
  CHECK_TRUE(h.sup.admit_measurement(measurement(101, 2000), h.now_us) == A::Duplicate);
  CHECK_EQUAL(fault_bit(Fault::VisionSequence), h.sup.latched());
  CHECK_EQUAL(0, h.sup.record(Fault::VisionSequence).axis);  // a duplicate
  CHECK_EQUAL(4U, h.sup.counters().measurements_refused);
}

TEST(SafetyDetectors, testThatSequenceNumbersAreFollowedAcrossTheirWrap) {
  Harness h;
  h.good_ticks(1);
  using A = Admission;
  CHECK_TRUE(h.sup.admit_measurement(measurement(0xFFFFFFFEU, 1), h.now_us) == A::Admitted);
  CHECK_TRUE(h.sup.admit_measurement(measurement(0xFFFFFFFFU, 2), h.now_us) == A::Admitted);
  CHECK_TRUE(h.sup.admit_measurement(measurement(0, 3), h.now_us) == A::Admitted);
  CHECK_TRUE(h.sup.admit_measurement(measurement(0xFFFFFFFFU, 4), h.now_us) == A::Old);
  CHECK_EQUAL(0U, h.sup.counters().sequence_lost);
}

TEST(SafetyDetectors, testThatASingleGapIsCountedButTolerated) {
  Harness h;
  h.good_ticks(1);
  CHECK_TRUE(h.sup.admit_measurement(measurement(1, 1), h.now_us) == Admission::Admitted);
  CHECK_TRUE(h.sup.admit_measurement(measurement(3, 3), h.now_us) == Admission::Admitted);
  CHECK_EQUAL(1U, h.sup.counters().sequence_lost);
  CHECK_EQUAL(0U, h.sup.latched());
}

TEST(SafetyDetectors, testThatBadFramesLeakOutOfTheBucket) {
  Harness h;
  h.link_used = true;
  h.good_ticks(1);
  // Three bad frames a second apart never fill a bucket of 3 leaking 1/s.
  for (int k = 0; k < 3; ++k) {
    ++h.link.crc_errors;
    h.good_ticks(1000);
  }
  CHECK_EQUAL(0U, h.sup.latched());
  CHECK_EQUAL(3U, h.sup.counters().bad_frames);
}

TEST(SafetyDetectors, testThatNonComputableValuesAreFaultsButDenormalsAreNot) {
  const Real bad[] = {std::numeric_limits<Real>::quiet_NaN(), std::numeric_limits<Real>::signaling_NaN(),
                      std::numeric_limits<Real>::infinity(), -std::numeric_limits<Real>::infinity(),
                      std::numeric_limits<Real>::max(), -std::numeric_limits<Real>::max()};
  for (const Real v : bad) CHECK_FALSE(is_computable(v));
  const Real fine[] = {std::numeric_limits<Real>::denorm_min(), -std::numeric_limits<Real>::denorm_min(),
                       std::numeric_limits<Real>::min() / 2, 0.0F, -0.0F, 1.0e17F};
  for (const Real v : fine) CHECK_TRUE(is_computable(v));
}

TEST(SafetyDetectors, testThatTheWorkspaceWallOnlyLetsTheToolBackIn) {
  Harness h;
  h.config.workspace_max_m.x() = 0.00005F;  // a small box: no encoder jump to leave it
  h.reconfigure();
  h.good_ticks(1);
  h.in.sensed.x_m = Vec3(0.00004F, 0, 0);
  h.step();
  h.in.sensed.x_m = Vec3(0.00006F, 0, 0);
  h.step();
  CHECK_EQUAL(fault_bit(Fault::WorkspaceExit), h.sup.latched());
  h.step();
  CHECK_TRUE(h.sup.request_clear());  // the position is fresh and finite: no deadlock outside
  const Vec3 out = h.sup.filter_command(Vec3(0.001F, 0.001F, 0), h.in.sensed.x_m, Vec3(1, 1, 0));
  CHECK_EQUAL(0.0F, out.x());    // further out: removed
  CHECK_EQUAL(0.001F, out.y());  // along the wall: kept
  const Vec3 back = h.sup.filter_command(Vec3(-0.001F, 0, 0), h.in.sensed.x_m, Vec3(-1, 0, 0));
  CHECK_EQUAL(-0.001F, back.x());
  // A hard fixture's command along (1, -0.5, 0) for a push (1, 1, 0): without
  // its outward x it would run against the push's y. It holds still.
  const Vec3 against = h.sup.filter_command(Vec3(0.001F, -0.0005F, 0), h.in.sensed.x_m, Vec3(1, 1, 0));
  CHECK_TRUE(against.isZero());
  h.step();
  CHECK_EQUAL(0U, h.sup.latched());  // outside but no new exit
}

// A code within force_rail_margin_codes of a rail, the margin itself
// included, is saturated; one code further in is not.
TEST(SafetyDetectors, testThatACodeOnTheRailMarginIsSaturatedAndOneInsideIsNot) {
  const std::int32_t margin = SafetyConfig().force_rail_margin_codes;
  const std::int32_t on_margin[] = {32767 - margin, -32768 + margin};
  for (const std::int32_t code : on_margin) {
    for (const std::int32_t inward : {0, 1}) {
      Harness h;
      h.good_ticks(5);
      h.in.codes[2] = code + (code > 0 ? -inward : inward);
      h.step();
      CHECK_EQUAL(inward == 0 ? fault_bit(Fault::ForceSaturated) : 0U, h.sup.latched());
    }
  }
}

// Each of the nine sensed components alone, not computable, latches
// NonFinite with that component on record (source | axis), at the tick it
// arrives; the other eight good.
TEST(SafetyDetectors, testThatEachSensedComponentAloneIsCheckedAndNamed) {
  const Real bad[] = {std::numeric_limits<Real>::quiet_NaN(), std::numeric_limits<Real>::infinity(),
                      -std::numeric_limits<Real>::infinity(), 2.0e18F};
  const std::uint8_t sources[] = {kWherePosition, kWhereVelocity, kWhereForce};
  for (int k = 0; k < 3; ++k) {
    for (int axis = 0; axis < 3; ++axis) {
      for (const Real v : bad) {
        Harness h;
        h.good_ticks(2);
        Vec3* vectors[] = {&h.in.sensed.x_m, &h.in.sensed.v_mps, &h.in.sensed.f_n};
        (*vectors[k])(axis) = v;
        h.step();
        CHECK_TRUE((h.sup.latched() & fault_bit(Fault::NonFinite)) != 0);
        CHECK_EQUAL(sources[k] | axis, h.sup.record(Fault::NonFinite).axis);
        CHECK_EQUAL(h.tick, h.sup.record(Fault::NonFinite).tick);
      }
    }
  }
}

// With no rail margin, the converter's own range decides: its end codes are
// saturated, one past them is out of range, one inside is good, on every
// channel.
TEST(SafetyDetectors, testThatWithoutAMarginTheRangeEndsAreSaturatedAndBeyondIsOutOfRange) {
  struct Case {
    std::int32_t code;
    std::uint32_t faults;
  };
  const Case cases[] = {{32767, fault_bit(Fault::ForceSaturated)}, {-32768, fault_bit(Fault::ForceSaturated)},
                        {32768, fault_bit(Fault::ForceOutOfRange)}, {-32769, fault_bit(Fault::ForceOutOfRange)},
                        {32766, 0U}, {-32767, 0U}};
  for (std::size_t ch = 1; ch < 6; ++ch) {
    for (const Case& c : cases) {
      Harness h;
      h.config.force_rail_margin_codes = 0;
      h.reconfigure();
      h.good_ticks(2);
      h.in.codes[ch] = c.code;
      h.step();
      CHECK_EQUAL(c.faults, h.sup.latched());
    }
  }
}

// An encoder step is a jump as soon as it is over max_joint_speed_mps T
// plus the margin, not only far over it.
TEST(SafetyDetectors, testThatAnEncoderStepJustOverItsLimitIsAJump) {
  const SafetyConfig defaults;
  const Real limit_m = defaults.max_joint_speed_mps * kPeriod + defaults.encoder_jump_margin_m;
  for (const Real factor : {0.8F, 1.2F}) {
    Harness h;
    h.good_ticks(5);
    h.in.sensed.x_m.x() = factor * limit_m;
    h.step();
    CHECK_EQUAL(factor > Real(1), (h.sup.latched() & fault_bit(Fault::EncoderJump)) != 0);
  }
}

TEST(SafetyDetectors, testThatIsotropicSlowIsBoundedAndAlongTheForce) {
  Harness h;
  const Vec3 f(3, 4, 0);
  const Real no_v_max = vf::kInfinity;
  const Vec3 v = h.sup.safe_command(Reaction::IsotropicSlow, f, 0.005F, no_v_max);
  DOUBLES_EQUAL(0.001, static_cast<double>(v.norm()), 1e-7);
  DOUBLES_EQUAL(0.6, static_cast<double>(v.x() / v.norm()), 1e-6);
  CHECK_TRUE(h.sup.safe_command(Reaction::Hold, f, 0.005F, no_v_max).isZero());
  const Vec3 weak = h.sup.safe_command(Reaction::IsotropicSlow, Vec3(0.01F, 0, 0), 0.005F, no_v_max);
  DOUBLES_EQUAL(0.00005, static_cast<double>(weak.x()), 1e-10);  // below the bound: c f itself
  const Vec3 nan_force(std::numeric_limits<Real>::quiet_NaN(), 0, 0);
  CHECK_TRUE(h.sup.safe_command(Reaction::IsotropicSlow, nan_force, 0.005F, no_v_max).isZero());
  // A fixture v_max below slow_speed_mps bounds the safe mode too.
  const Vec3 capped = h.sup.safe_command(Reaction::IsotropicSlow, f, 0.005F, 0.0004F);
  DOUBLES_EQUAL(0.0004, static_cast<double>(capped.norm()), 1e-9);
  DOUBLES_EQUAL(0.6, static_cast<double>(capped.x() / capped.norm()), 1e-6);
  // Above it, slow_speed_mps alone.
  DOUBLES_EQUAL(0.001, static_cast<double>(h.sup.safe_command(Reaction::IsotropicSlow, f, 0.005F, 0.01F).norm()), 1e-7);
}

TEST(SafetyDetectors, testThatVisionStalenessFollowsTheMeasuredFrameRate) {
  for (const int rate_hz : {30, 60}) {
    Harness h;
    h.good_ticks(1);
    h.in.vision_used = false;
    // Frames every 1000 / rate ms for half a second.
    std::uint64_t last_frame_us = 0;
    std::uint64_t next_us = h.now_us;
    for (int k = 0; k < 500; ++k) {
      h.now_us += kPeriodUs;
      if (h.now_us >= next_us) {
        last_frame_us = h.now_us;
        next_us += 1000000U / static_cast<unsigned>(rate_hz);
      }
      CHECK_FALSE(h.sup.check_vision(true, last_frame_us, h.now_us, 0.1F));
    }
    // Stopped: stale once older than 3 frame intervals (capped at 0.1 s).
    const Real threshold_s = 3.0F / static_cast<Real>(rate_hz);
    const std::uint64_t stale_us = last_frame_us + static_cast<std::uint64_t>(threshold_s * 1e6F) + kPeriodUs;
    const std::uint64_t early_us = last_frame_us + static_cast<std::uint64_t>(threshold_s * 0.8F * 1e6F);
    CHECK_FALSE(h.sup.check_vision(true, last_frame_us, early_us, 0.1F));
    CHECK_TRUE(h.sup.check_vision(true, last_frame_us, stale_us, 0.1F));
    CHECK_EQUAL(fault_bit(Fault::VisionStale), h.sup.latched());
  }
}

TEST(SafetyDetectors, testThatEveryThresholdIsChecked) {
  SafetyConfig c;
  CHECK_TRUE(check(c).ok());
  c.max_velocity_mps = std::numeric_limits<Real>::quiet_NaN();
  STRCMP_EQUAL("safety.max_velocity_mps", check(c).field);
  c = SafetyConfig();
  c.workspace_min_m.y() = 0.2F;
  const vf::ConfigError e = check(c);
  STRCMP_EQUAL("safety.workspace_min_m", e.field);
  CHECK_EQUAL(1, e.index);
  c = SafetyConfig();
  c.force_code_min = 10;
  c.force_code_max = 10;
  STRCMP_EQUAL("safety.force_code_min", check(c).field);
  c = SafetyConfig();
  c.slow_speed_mps = 1;
  STRCMP_EQUAL("safety.slow_speed_mps", check(c).field);
  c = SafetyConfig();
  c.overrun_factor = 1;
  STRCMP_EQUAL("safety.overrun_factor", check(c).field);
}

TEST(SafetyDetectors, testThatCountersSaturateInsteadOfWrapping) {
  Harness h;
  h.good_ticks(1);
  h.link_used = true;
  h.step();
  h.link.crc_errors = 0xFFFFFFF0U;
  h.link.version_errors = 0xFFFFFFF0U;  // dropped() saturates at 2^32 - 1
  h.step();
  h.link.crc_errors = 0xFFFFFFFFU;
  h.step();
  CHECK_EQUAL(0xFFFFFFFFU, h.sup.counters().bad_frames);
}

TEST(SafetyDetectors, testThatNamesCoverTheTable) {
  for (std::size_t i = 0; i < kFaultCount; ++i) {
    CHECK_TRUE(std::strcmp("unknown", fault_name(i)) != 0);
    CHECK_TRUE(std::strcmp("unknown", fault_cause(i)) != 0);
  }
  STRCMP_EQUAL("unknown", fault_name(kFaultCount));
  STRCMP_EQUAL("disable", reaction_name(Reaction::Disable));
}

// The timing checks compare whole microseconds against a limit found at
// configuration (microseconds_within); the answers are those in seconds.
TEST(SafetyDetectors, testThatTheMicrosecondLimitsGiveTheAnswersOfTheSecondsTheyStandFor) {
  const Real limits_s[] = {1.5F * 0.001F, 1.5F * 0.0001F, 1.5F * 0.01F, 1000.0F * 0.01F, 2 * 0.001F,
                           0.25F,         60.0F,          1e-6F,        0.0F,            1.0F};
  for (const Real limit_s : limits_s) {
    const std::uint64_t within_us = microseconds_within(limit_s);
    const std::uint64_t low = within_us > 1000 ? within_us - 1000 : 0;
    for (std::uint64_t d = low; d <= within_us + 1000; ++d) {
      const bool longer_in_seconds = seconds_between(0, d) > limit_s;
      if (longer_in_seconds != (d > within_us)) {
        char what[96];
        std::snprintf(what, sizeof what, "limit %g s, %llu us: %d in seconds", static_cast<double>(limit_s),
                      static_cast<unsigned long long>(d), longer_in_seconds ? 1 : 0);
        FAIL(what);
      }
    }
  }
  CHECK_TRUE(microseconds_within(std::numeric_limits<Real>::infinity()) == ~std::uint64_t{0});

  // A tick 1.5 periods late is not an overrun; one microsecond more is.
  SafetyConfig c;
  const std::uint64_t late_us = microseconds_within(c.overrun_factor * kPeriod);
  CHECK_EQUAL(1500U, late_us);
  for (const std::uint64_t gap_us : {late_us, late_us + 1}) {
    Detectors d;
    CHECK_TRUE(d.configure(c, kPeriod).ok());
    d.begin_tick(1, 1000, true);
    d.end_tick();
    d.begin_tick(2, 1000 + gap_us, true);
    d.end_tick();
    CHECK_EQUAL(gap_us > late_us ? fault_bit(Fault::LoopOverrun) : 0U, d.latched());
    DOUBLES_EQUAL(static_cast<double>(seconds_between(0, gap_us)), static_cast<double>(d.devices.worst_interval_s()),
                  0.0);
  }
  // Host silence: 0.25 s of it is within, a microsecond more latches.
  c.host_silence_s = 0.25F;
  const std::uint64_t silent_us = microseconds_within(c.host_silence_s);
  for (const std::uint64_t gap_us : {silent_us, silent_us + 1}) {
    Detectors d;
    CHECK_TRUE(d.configure(c, kPeriod).ok());
    d.driving = true;
    vf::protocol::DecoderCounters frames;
    frames.frames_ok = 1;
    d.check_link(frames, 1000);
    d.check_link(frames, 1000 + gap_us);
    CHECK_EQUAL(gap_us > silent_us ? fault_bit(Fault::HostSilence) : 0U, d.latched());
  }
}

// is_computable decides on the bits: the answers of |x| < kMaxComputable for
// every kind of float, and for a million bit patterns.
TEST(SafetyDetectors, testThatComputableOnTheBitsIsTheComparisonOfTheMagnitude) {
  const Real inf = std::numeric_limits<Real>::infinity();
  const Real special[] = {0.0F,
                          -0.0F,
                          std::numeric_limits<Real>::denorm_min(),
                          std::numeric_limits<Real>::min(),
                          1.0F,
                          kMaxComputable,
                          std::nextafter(kMaxComputable, 0.0F),
                          std::nextafter(kMaxComputable, inf),
                          std::numeric_limits<Real>::max(),
                          inf,
                          std::numeric_limits<Real>::quiet_NaN(),
                          std::numeric_limits<Real>::signaling_NaN()};
  for (const Real x : special) {
    for (const Real s : {x, -x}) {
      if (is_computable(s) != (std::fabs(s) < kMaxComputable)) {
        char what[64];
        std::snprintf(what, sizeof what, "is_computable(%g) disagrees", static_cast<double>(s));
        FAIL(what);
      }
    }
  }
  std::uint32_t bits = 12345U;
  for (int k = 0; k < 1000000; ++k) {
    bits = bits * 1664525U + 1013904223U;  // every bit pattern class: NaNs, infs, denormals
    Real x = 0;
    std::memcpy(&x, &bits, sizeof x);
    if (is_computable(x) != (std::fabs(x) < kMaxComputable)) {
      char what[64];
      std::snprintf(what, sizeof what, "is_computable disagrees for bits 0x%08x", static_cast<unsigned>(bits));
      FAIL(what);
    }
  }
}
