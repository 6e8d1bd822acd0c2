#include "vfsim/world/runtime_controller.hpp"

#include "vf/board/sim/board.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace vfsim::world {

namespace {
vf::Real real(double x) { return static_cast<vf::Real>(x); }
Vec3d from_core(const vf::Vec3& v) { return v.cast<double>(); }
}  // namespace

// The sim board, its host link's transmitted bytes hashed (the telemetry
// stream's SHA-256).
struct RuntimeController::Wiring {
  struct HashSink final : vf::board::sim::ByteSink {
    Sha256 hash;
    bool enabled = true;
    void put(const std::uint8_t* data, std::size_t size) override {
      if (enabled) hash.update(data, size);
    }
  };
  vf::board::sim::Board board;
  HashSink tx_hash;
  std::vector<std::uint8_t> rx;  // this tick's bytes for the firmware
};

vf::runtime::ControllerConfig runtime_config(const ControllerSpec& cfg, double tick_hz, double tare_s) {
  vf::runtime::ControllerConfig c;
  c.rate_hz = real(tick_hz);
  if (cfg.fixture_hz > 0) c.fixture_rate_divisor = static_cast<std::uint16_t>(std::lround(tick_hz / cfg.fixture_hz));
  for (std::size_t i = 0; i < 3; ++i) c.sensing.axis[i].counts_per_m = real(cfg.counts_per_m[i]);
  c.sensing.force_channels = static_cast<std::uint8_t>(kForceChannels);
  c.sensing.calibration.setZero();
  c.sensing.calibration.leftCols<6>() = cfg.force_calibration.cast<vf::Real>();
  c.sensing.sensor_to_base = cfg.force_sensor_to_base.cast<vf::Real>();
  // tare_s as samples, within the row's range (tare_s = 0: one sample).
  const vf::ParamInfo& tare = vf::param_info(vf::ParamKey::TareSamples);
  c.sensing.tare_samples = static_cast<std::uint16_t>(
      std::clamp(std::lround(tare_s * tick_hz), static_cast<long>(tare.min), static_cast<long>(tare.max)));
  for (int i = 0; i < 3; ++i) {
    c.servo.gains.k_p(i) = real(cfg.servo.k_p_N_per_m);
    c.servo.gains.k_v(i) = real(cfg.servo.k_v_N_s_per_m);
    c.servo.newtons_per_duty(i) = real(cfg.peak_force_N[static_cast<std::size_t>(i)]);
  }
  c.sensing.velocity_cutoff_hz = real(cfg.servo.velocity_filter_hz);
  c.fixture = make_fixture_config(cfg);
  if (cfg.fixture == FixtureChoice::CurveVision) {
    c.fixture.kind = vf::FixtureKind::Curve;
    c.vision_mode = vf::runtime::VisionMode::Paper;
    c.vision_timeout_s = real(cfg.vision_timeout_s);
    // send_measurement adds the tool position at receipt to the image offset
    // measured at capture; the capture time is on the world's clock, which
    // is also the runtime's.
    c.vision_prediction.latency_compensation = cfg.vision_compensated;
    c.vision_prediction.curvature_feed_forward = cfg.vision_compensated;
    c.vision_prediction.point_uses_position_at_receipt = true;
  }
  c.progress.stall_time_s = real(cfg.stall_time_s);
  c.progress.min_progress_m = real(cfg.stall_progress_m);
  c.telemetry_decimation = static_cast<std::uint16_t>(std::max(1.0, tick_hz / 100.0));  // 100 Hz
  // The world's 12-bit offset-binary converter.
  c.safety.force_code_min = 0;
  c.safety.force_code_max = 4095;
  c.safety.force_rail_margin_codes = 1;
  // Simulated time: no tick is ever late.
  return c;
}

RuntimeController::RuntimeController(const ControllerSpec& cfg, double tick_hz, double tare_s,
                                     bool hash_telemetry)
    : cfg_(cfg), dev_(std::make_unique<Wiring>()), feed_(cfg) {
  dev_->tx_hash.enabled = hash_telemetry;
  dev_->board.host_link.set_sink(&dev_->tx_hash);
  path_ = std::make_unique<vf::PathBuffer<>>();
  tracker_ = std::make_unique<vf::ClosestPointTrackerBuffer<>>();
  fill_path(*path_, cfg.path_m);
  runtime_ = std::make_unique<vf::runtime::Runtime>(dev_->board.devices(), *path_, *tracker_);
  const vf::ConfigError err = runtime_->configure(runtime_config(cfg, tick_hz, tare_s));
  if (!err.ok())
    throw std::invalid_argument(std::string("the runtime rejects its configuration: ") +
                                (err.field != nullptr ? err.field : "?") + ": " +
                                (err.problem != nullptr ? err.problem : "?"));
}

RuntimeController::~RuntimeController() = default;

bool is_fine_positioning(vf::Mode m) {
  return m == vf::Mode::FineFree || m == vf::Mode::FineHard || m == vf::Mode::SnapVelocity ||
         m == vf::Mode::SnapAcceleration || m == vf::Mode::Reached;
}

HostLinkFeed::HostLinkFeed(const ControllerSpec& cfg)
    : camera_(cfg.camera) {}

void HostLinkFeed::append(const ControllerInput& in, const Vec3d& x_a, std::vector<std::uint8_t>& out) {
  std::uint8_t buf[vf::protocol::kMaxWireFrame];
  if (!started_) {
    // Start: the runtime tares (hands off) and then runs.
    vf::protocol::Command start;
    start.command = static_cast<std::uint8_t>(vf::protocol::CommandCode::Start);
    const std::size_t n = encoder_.encode(start, buf, sizeof buf);
    out.insert(out.end(), buf, buf + n);
    started_ = true;
  }
  if (!in.new_measurement || !in.measurement.path_visible) return;
  // The tracker converts to the base frame with the robot's position now,
  // which makes the measured offset act as e directly (the paper's way).
  const vf::protocol::TrackerMeasurement msg = camera_.base_frame_message(in.measurement, x_a);
  const std::size_t n = encoder_.encode(msg, buf, sizeof buf);
  out.insert(out.end(), buf, buf + n);
}

const ControllerState& RuntimeController::step(const ControllerInput& in, double dt_s) {
  (void)dt_s;
  vf::board::sim::Board& b = dev_->board;
  b.clock.set_us(static_cast<std::uint64_t>(std::llround(in.t_s * 1e6)));
  // The low 32 bits of the count: a 32-bit hardware counter.
  for (std::size_t i = 0; i < 3; ++i) b.encoders.set_count(i, static_cast<std::uint32_t>(in.counts[i]));
  for (std::size_t i = 0; i < vf::hal::kMaxForceChannels; ++i) b.force.set_code(i, i < kForceChannels ? in.force_codes[i] : 0);
  b.force.set_channel_count(static_cast<std::uint8_t>(kForceChannels));
  b.force.set_status(in.force_saturated ? vf::hal::kForceSaturated : vf::hal::kForceOk);
  dev_->rx.clear();
  feed_.append(in, st_.x_a, dev_->rx);
  if (in.link_bytes != nullptr) dev_->rx.insert(dev_->rx.end(), in.link_bytes->begin(), in.link_bytes->end());
  if (!b.host_link.push_rx(dev_->rx.data(), dev_->rx.size()))
    throw std::runtime_error("the firmware's host link is full: " + std::to_string(b.host_link.rx_pending()) +
                             " bytes unread");
  runtime_->tick();

  const vf::runtime::StateRecord& s = runtime_->controller().state();
  st_.x_a = from_core(s.sensed.x_m);
  st_.f = from_core(s.sensed.f_n);
  st_.v_est = from_core(s.sensed.v_mps);
  st_.v_cmd = from_core(s.v_command_mps);
  st_.x_d = from_core(s.servo.x_d_m);
  for (std::size_t i = 0; i < 3; ++i)
    st_.duty[i] = b.motors.enabled() ? static_cast<double>(b.motors.duty(i)) : 0.0;
  st_.error = from_core(s.fixture.error);
  st_.c_tau_eff = static_cast<double>(s.fixture.c_tau_eff);
  st_.mode = s.fixture.mode;
  st_.have_vision = !s.reference.vision_stale;
  st_.target_reached = st_.target_reached || s.fixture.reached || s.fixture.mode == vf::Mode::Reached;
  st_.fine_engaged = is_fine_positioning(s.fixture.mode);
  st_.task_segment = s.fixture.task_segment;
  st_.faults = s.faults;
  st_.stalled = s.stalled;
  return st_;
}

std::string RuntimeController::telemetry_sha256() {
  if (!dev_->tx_hash.enabled) return "";
  Sha256 copy = dev_->tx_hash.hash;
  return copy.hex();
}

bool RuntimeController::brake() const { return dev_->board.motors.brake(); }

std::uint64_t RuntimeController::telemetry_bytes() const { return dev_->board.host_link.tx_bytes(); }

}  // namespace vfsim::world
