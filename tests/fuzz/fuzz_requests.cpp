// libFuzzer: the task and parameter decoders and what the runtime does with
// them. Input: a sequence of records (one byte: which request, then its
// payload of the size the next byte says), decoded as ParamSet, TaskUpload,
// Command, TrackerMeasurement or CameraCalibration and handed through the
// host link's translation to the Controller between control ticks with fake
// devices. Whatever the host
// sends, the PWM stays finite and inside [-1, 1], and a motor is only
// driven when no severe fault is latched.
#include "vf/link/host_link.hpp"

#include "fakes/fake_encoders.hpp"
#include "fakes/fake_force_adc.hpp"
#include "fakes/fake_motor_pwm.hpp"

#include <cstdlib>

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

struct Rig {
  vf::PathBuffer<256> path;
  vf::ClosestPointTrackerBuffer<256> tracker;
  vf::runtime::Controller controller{path, tracker};
  vf::runtime::HostLink link{controller, path};
  vf_test::FakeEncoders encoders;
  vf_test::FakeForceAdc force;
  vf_test::FakeMotorPwm motors;
  std::uint64_t now_us = 0;
};

template <class M>
bool decode(const std::uint8_t* p, std::size_t n, M& m) {
  return vf::protocol::decode_payload(p, n, m);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vf::protocol;
  static Rig* rig = nullptr;
  delete rig;  // a fresh controller per input: reproducible crashes
  rig = new Rig();
  vf::runtime::ControllerConfig config;
  config.sensing.tare_samples = 2;
  (void)rig->controller.configure(config);
  std::size_t i = 0;
  while (i + 2 <= size) {
    const std::uint8_t kind = data[i];
    std::size_t n = data[i + 1];
    i += 2;
    if (n > size - i) n = size - i;
    const std::uint8_t* p = data + i;
    i += n;
    switch (kind % 6) {
      case 0: {
        ParamSet m;
        if (decode(p, n, m)) (void)rig->link.handle(m);
        break;
      }
      case 1: {
        TaskUpload m;
        if (decode(p, n, m)) (void)rig->link.handle(m);
        break;
      }
      case 2: {
        Command m;
        if (decode(p, n, m)) (void)rig->link.handle(m);
        break;
      }
      case 3: {
        TrackerMeasurement m;
        if (decode(p, n, m)) (void)rig->link.handle(m, rig->now_us);
        break;
      }
      case 4: {
        CameraCalibration m;
        if (decode(p, n, m)) (void)rig->link.handle(m);
        break;
      }
      default: {
        // Device data for the next ticks: encoder counts and force codes.
        for (std::size_t k = 0; k < n && k < 9; ++k) {
          if (k < 3) rig->encoders.advance(k, static_cast<std::int8_t>(p[k]));
          else rig->force.set_code(k - 3, static_cast<std::int8_t>(p[k]) * 20);
        }
        break;
      }
    }
    for (int t = 0; t < 3; ++t) {
      rig->now_us += 1000;
      rig->controller.tick(rig->encoders, rig->force, rig->motors, rig->now_us);
      for (std::size_t a = 0; a < 3; ++a) {
        const float d = rig->motors.duty(a);
        check(vf::is_finite(d) && d >= -1.0F && d <= 1.0F);
        if (!rig->motors.enabled()) check(d == 0.0F);
      }
      if (rig->controller.faults().reaction() == vf::safety::Reaction::Disable) check(!rig->motors.enabled());
    }
  }
  return 0;
}
