#pragma once
// The firmware's own controller in the world: vf::runtime::Runtime (the
// firmware's control tick: host link, sensing, vision, fixture, scaling, the
// eq. (16) servo, PWM, telemetry, the safety supervisor) on the sim board
// (boards/sim), whose memory drivers the world writes and reads each tick
// (docs/world-models.md, "Controllers").
// - The encoders and force ADC get the world's robot and force sensor
//   before the tick, the motors' duties, enable and brake are read after
//   it; the clock is simulated time.
// - The host link is the sim board's serial port: the world's tracker sends
//   TrackerMeasurement frames and the Start command into it byte for byte,
//   and every byte the firmware sends back (telemetry, acks, fault
//   reports) is hashed into telemetry_sha256.
#include "vfsim/world/controller.hpp"
#include "vfsim/world/sha256.hpp"

#include "vf/hal/hal.hpp"
#include "vf/link/runtime.hpp"

#include <memory>
#include <vector>

namespace vfsim::world {

// The runtime configuration a world ControllerSpec stands for. One place,
// so that the in-process runtime and the HIL firmware (HilController) run
// the same configuration.
vf::runtime::ControllerConfig runtime_config(const ControllerSpec& cfg, double tick_hz, double tare_s);

// The fixture is inside the switching sphere S(rho) (fine positioning).
bool is_fine_positioning(vf::Mode m);

// The bytes the world sends on the firmware's host link: Start at the first
// tick, then every visible tracker measurement, numbered by one encoder. The
// in-process and the HIL controller both send exactly these bytes.
class HostLinkFeed {
 public:
  explicit HostLinkFeed(const ControllerSpec& cfg);
  // Appends this tick's frames; x_a is the position the controller reported
  // last (the tracker places the measured offset with it).
  void append(const ControllerInput& in, const Vec3d& x_a, std::vector<std::uint8_t>& out);

 private:
  CameraGeometry camera_;
  vf::protocol::MessageEncoder encoder_;
  bool started_ = false;
};

class RuntimeController final : public ControllerUnderTest {
 public:
  // `tare_s`: the Start command's tare (the hands-off time of the scenario).
  // Throws std::invalid_argument when the runtime rejects the configuration.
  RuntimeController(const ControllerSpec& cfg, double tick_hz, double tare_s, bool hash_telemetry = true);
  ~RuntimeController() override;
  const ControllerState& step(const ControllerInput& in, double dt_s) override;
  std::string telemetry_sha256() override;
  bool brake() const override;
  std::uint64_t telemetry_bytes() const;

 private:
  struct Wiring;

  ControllerSpec cfg_;
  std::unique_ptr<Wiring> dev_;
  std::unique_ptr<vf::PathBuffer<>> path_;
  std::unique_ptr<vf::ClosestPointTrackerBuffer<>> tracker_;
  std::unique_ptr<vf::runtime::Runtime> runtime_;
  HostLinkFeed feed_;
  ControllerState st_;
};

}  // namespace vfsim::world
