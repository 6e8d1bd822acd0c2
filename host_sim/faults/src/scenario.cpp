#include "vfsim/faults/scenario.hpp"

#include "toml_reader.hpp"
#include "vf/board/sim/board.hpp"
#include "vf/link/runtime.hpp"

#include <cmath>
#include <memory>

namespace vfsim::faults {
namespace {

using vf::hal::kAxisCount;
using vf::hal::kMaxForceChannels;

// The operator's hand on the sim board's 6-channel sensor: 1 mN per code,
// +-2 codes of noise; the encoders: the stage's position at 1 um per count.
// The runtime reads each device once a tick, so they are set before it.
void sense(const vf::board::sim::Plant& stage, const double (&hand_n)[3], Draw& noise,
           vf::board::sim::MemoryEncoders& encoders, vf::board::sim::MemoryForceAdc& force) {
  for (std::size_t i = 0; i < kAxisCount; ++i)
    encoders.set_count(i, static_cast<std::uint32_t>(static_cast<std::int64_t>(std::llround(stage.position_m(i) * 1e6))));
  for (std::size_t i = 0; i < kMaxForceChannels; ++i) {
    const double f = i < 3 ? hand_n[i] : 0.0;
    force.set_code(i, static_cast<std::int32_t>(std::lround(f * 1000.0)) + static_cast<std::int32_t>(noise.between(-2, 2)));
  }
}

// What the host link carries to the test: every byte the firmware sends.
struct Recorder final : vf::board::sim::ByteSink {
  std::vector<std::uint8_t> tx;
  void put(const std::uint8_t* data, std::size_t size) override { tx.insert(tx.end(), data, data + size); }
};

int fault_code(const std::string& name) {
  for (std::size_t i = 0; i < vf::safety::kFaultCount; ++i) {
    if (name == vf::safety::fault_name(i)) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace

FaultScenario load_fault_scenario(const std::string& path) {
  const TomlReader r(path);
  const toml::table& root = r.root();
  r.check_keys(root, "file", {"scenario", "controller", "operator", "fault", "link", "expect"});
  FaultScenario s;
  const toml::table* sc = r.table(root, "scenario", "[scenario]", true);
  r.check_keys(*sc, "[scenario]", {"name", "description", "duration_s", "rate_hz", "seed"});
  s.name = r.string(*sc, "[scenario]", "name");
  s.description = r.string(*sc, "[scenario]", "description");
  s.duration_s = r.number_in(*sc, "[scenario]", "duration_s", 0, 60, true);
  s.rate_hz = r.number_or(*sc, "[scenario]", "rate_hz", 1000);
  if (r.has(*sc, "seed")) s.seed = static_cast<std::uint64_t>(r.integer(*sc, "[scenario]", "seed"));
  if (const toml::table* c = r.table(root, "controller", "[controller]", false)) {
    r.check_keys(*c, "[controller]", {"vision_mode", "vision_rate_hz", "vision_safe_mode", "c", "c_tau", "k_d"});
    if (r.has(*c, "vision_mode")) s.vision_mode = r.string(*c, "[controller]", "vision_mode");
    if (s.vision_mode != "off" && s.vision_mode != "paper") r.fail(c->get("vision_mode"), "[controller]", "vision_mode", "must be \"off\" or \"paper\"");
    s.vision_rate_hz = r.number_or(*c, "[controller]", "vision_rate_hz", 30);
    if (r.has(*c, "vision_safe_mode")) s.vision_safe_mode = r.string(*c, "[controller]", "vision_safe_mode");
    if (s.vision_safe_mode != "stop" && s.vision_safe_mode != "isotropic-slow") {
      r.fail(c->get("vision_safe_mode"), "[controller]", "vision_safe_mode", "must be \"stop\" or \"isotropic-slow\"");
    }
    s.c = r.number_or(*c, "[controller]", "c", s.c);
    s.c_tau = r.number_or(*c, "[controller]", "c_tau", s.c_tau);
    s.k_d = r.number_or(*c, "[controller]", "k_d", s.k_d);
  }
  if (const toml::table* o = r.table(root, "operator", "[operator]", false)) {
    r.check_keys(*o, "[operator]", {"force_n", "start_s"});
    if (r.has(*o, "force_n")) {
      const vf::Vec3 f = r.vec3(*o, "[operator]", "force_n");
      for (int i = 0; i < 3; ++i) s.operator_force_n[i] = static_cast<double>(f(i));
    }
    s.operator_start_s = r.number_or(*o, "[operator]", "start_s", s.operator_start_s);
  }
  if (const toml::table* f = r.table(root, "fault", "[fault]", false)) {
    r.check_keys(*f, "[fault]", {"channel", "mode", "start_s", "delay_ticks", "dropout_probability", "noise_amplitude", "burst_ticks"});
    const std::string channel = r.string(*f, "[fault]", "channel");
    if (channel == "encoders") s.channel = FaultChannel::Encoders;
    else if (channel == "force") s.channel = FaultChannel::Force;
    else if (channel == "vision") s.channel = FaultChannel::Vision;
    else if (channel == "link") s.channel = FaultChannel::Link;
    else r.fail(f->get("channel"), "[fault]", "channel", "must be encoders, force, vision or link");
    if (s.channel != FaultChannel::Link) {
      const std::string mode = r.string(*f, "[fault]", "mode");
      if (!parse_channel_mode(mode, s.fault.mode)) {
        r.fail(f->get("mode"), "[fault]", "mode", "must be off, stuck, garbage, delayed, intermittent or noise-burst");
      }
    }
    s.fault_start_s = r.number_in(*f, "[fault]", "start_s", 0, s.duration_s);
    if (r.has(*f, "delay_ticks")) s.fault.delay_ticks = static_cast<std::uint32_t>(r.integer(*f, "[fault]", "delay_ticks"));
    s.fault.dropout_probability = r.number_or(*f, "[fault]", "dropout_probability", s.fault.dropout_probability);
    if (r.has(*f, "noise_amplitude")) s.fault.noise_amplitude = r.integer(*f, "[fault]", "noise_amplitude");
    if (r.has(*f, "burst_ticks")) s.fault.burst_ticks = static_cast<std::uint32_t>(r.integer(*f, "[fault]", "burst_ticks"));
  }
  if (const toml::table* l = r.table(root, "link", "[link]", false)) {
    r.check_keys(*l, "[link]", {"drop_byte", "flip_bit", "truncate_frame", "duplicate_frame", "reorder_frame", "burst_start", "burst_bytes"});
    s.link.drop_byte = r.number_in(*l, "[link]", "drop_byte", 0, 1);
    s.link.flip_bit = r.number_or(*l, "[link]", "flip_bit", 0);
    s.link.truncate_frame = r.number_or(*l, "[link]", "truncate_frame", 0);
    s.link.duplicate_frame = r.number_or(*l, "[link]", "duplicate_frame", 0);
    s.link.reorder_frame = r.number_or(*l, "[link]", "reorder_frame", 0);
    s.link.burst_start = r.number_or(*l, "[link]", "burst_start", 0);
    if (r.has(*l, "burst_bytes")) s.link.burst_bytes = static_cast<std::uint32_t>(r.integer(*l, "[link]", "burst_bytes"));
  }
  const toml::table* e = r.table(root, "expect", "[expect]", true);
  r.check_keys(*e, "[expect]", {"fault", "reaction", "report_within_s", "stop_within_s", "stop_speed_mps", "max_path_error_m", "no_fault", "no_telemetry_lost"});
  if (r.has(*e, "fault")) {
    s.expect_fault = r.string(*e, "[expect]", "fault");
    if (fault_code(s.expect_fault) < 0) r.fail(e->get("fault"), "[expect]", "fault", "is not a fault name of docs/safety.md");
  }
  if (r.has(*e, "reaction")) s.expect_reaction = r.string(*e, "[expect]", "reaction");
  s.report_within_s = r.number_or(*e, "[expect]", "report_within_s", -1);
  s.stop_within_s = r.number_or(*e, "[expect]", "stop_within_s", -1);
  s.stop_speed_mps = r.number_or(*e, "[expect]", "stop_speed_mps", s.stop_speed_mps);
  s.max_path_error_m = r.number_or(*e, "[expect]", "max_path_error_m", -1);
  if (const auto* b = e->get_as<bool>("no_fault")) s.expect_no_fault = b->get();
  if (const auto* b = e->get_as<bool>("no_telemetry_lost")) s.expect_no_telemetry_lost = b->get();
  return s;
}

FaultRunResult run_fault_scenario(const FaultScenario& s) {
  FaultRunResult res;
  // The sim board behind the injectors, around the mass-damper stage.
  auto board = std::make_unique<vf::board::sim::Board>();
  vf::board::sim::MassDamperPlant stage;
  double hand_n[3] = {0, 0, 0};
  Draw force_noise(s.seed * 3 + 1);
  Recorder sent;
  board->host_link.set_sink(&sent);
  FaultyEncoders encoders(board->encoders, s.seed * 3 + 2);
  FaultyForceAdc force(board->force, s.seed * 3 + 3);
  FaultySerialPort link(board->host_link, LinkFaultConfig{}, s.seed * 3 + 4);
  const vf::hal::Devices devices{encoders, force, board->motors, link, board->clock, board->watchdog};
  auto path = std::make_unique<vf::PathBuffer<1024>>();
  auto tracker = std::make_unique<vf::ClosestPointTrackerBuffer<1024>>();
  auto runtime = std::make_unique<vf::runtime::Runtime>(devices, *path, *tracker);

  vf::runtime::ControllerConfig config;
  config.rate_hz = static_cast<vf::Real>(s.rate_hz);
  config.vision_mode = s.vision_mode == "paper" ? vf::runtime::VisionMode::Paper : vf::runtime::VisionMode::Off;
  // The paper's vision mode follows the measured curve.
  if (config.vision_mode == vf::runtime::VisionMode::Paper) config.fixture.kind = vf::FixtureKind::Curve;
  config.fixture.admittance = {static_cast<vf::Real>(s.c), static_cast<vf::Real>(s.c_tau)};
  config.fixture.k_d = static_cast<vf::Real>(s.k_d);
  config.safety.vision_safe_mode =
      s.vision_safe_mode == "stop" ? vf::safety::VisionSafeMode::Stop : vf::safety::VisionSafeMode::IsotropicSlow;
  config.safety.force_stuck_s = 0.25F;  // the simulated sensor has noise
  const vf::ConfigError ce = runtime->configure(config);
  if (!ce.ok()) {
    res.passed = false;
    res.failures.push_back(std::string("configuration: ") + ce.field + " " + ce.problem);
    return res;
  }

  vf::protocol::MessageEncoder host;
  auto send = [&](const auto& m) {
    std::uint8_t wire[vf::protocol::kMaxWireFrame];
    const std::size_t n = host.encode(m, wire, sizeof wire);
    if (!board->host_link.push_rx(wire, n)) throw ConfigError(s.name + ": the host link to the firmware is full");
  };
  vf::protocol::Command start;
  start.command = static_cast<std::uint8_t>(vf::protocol::CommandCode::Start);
  send(start);

  const double dt = 1.0 / s.rate_hz;
  const auto ticks = static_cast<std::uint32_t>(std::llround(s.duration_s * s.rate_hz));
  res.fault_start_tick = static_cast<std::uint32_t>(std::llround(s.fault_start_s * s.rate_hz));
  const auto operator_tick = static_cast<std::uint32_t>(std::llround(s.operator_start_s * s.rate_hz));
  const auto stop_tick = s.stop_within_s >= 0
                             ? res.fault_start_tick + static_cast<std::uint32_t>(std::llround(s.stop_within_s * s.rate_hz))
                             : ticks + 1;
  ChannelFault fault = s.fault;
  fault.start_tick = res.fault_start_tick;
  if (s.channel == FaultChannel::Encoders) encoders.set_fault(fault);
  if (s.channel == FaultChannel::Force) force.set_fault(fault);
  ChannelFault vision_fault;
  if (s.channel == FaultChannel::Vision) {
    vision_fault = s.fault;
    vision_fault.start_tick = static_cast<std::uint32_t>(std::llround(s.fault_start_s * s.vision_rate_hz));
  }
  VisionInjector vision(vision_fault, s.seed * 3 + 5);
  const int expected = s.expect_fault.empty() ? -1 : fault_code(s.expect_fault);

  vf::protocol::FrameDecoder decoder;
  std::size_t decoded = 0;
  std::int64_t last_telemetry = -1;
  std::uint32_t sequence = 0;
  double next_frame_s = 0;
  bool ever_faulted = false;
  for (std::uint32_t k = 1; k <= ticks; ++k) {
    board->clock.set_us(static_cast<std::uint64_t>(std::llround(static_cast<double>(k) * dt * 1e6)));
    const double t = static_cast<double>(k) * dt;
    if (k >= operator_tick) {
      for (int i = 0; i < 3; ++i) hand_n[i] = s.operator_force_n[i];
    }
    if (s.channel == FaultChannel::Link && k == res.fault_start_tick) link.faults().set(s.link);
    if (s.vision_mode == "paper" && t >= next_frame_s) {
      next_frame_s += 1.0 / s.vision_rate_hz;
      vf::protocol::TrackerMeasurement m;
      m.sequence = ++sequence;
      m.capture_time_us = board->clock.now_us();
      m.point[0] = static_cast<float>(stage.position_m(0));  // the path is the x axis
      m.tangent[0] = 1;
      if (vision.apply(m)) send(m);
    }
    sense(stage, hand_n, force_noise, board->encoders, board->force);
    runtime->tick();
    stage.step(vf::board::sim::actuation(board->motors), hand_n, dt);
    const auto& st = runtime->controller().state();
    if (st.faults != 0) ever_faulted = true;
    if (k >= operator_tick) res.max_path_error_m = std::fmax(res.max_path_error_m, std::fabs(stage.position_m(1)));
    if (k >= stop_tick) {
      const double speed = std::sqrt(stage.velocity_mps(0) * stage.velocity_mps(0) +
                                     stage.velocity_mps(1) * stage.velocity_mps(1) +
                                     stage.velocity_mps(2) * stage.velocity_mps(2));
      res.max_speed_after_stop_mps = std::fmax(res.max_speed_after_stop_mps, speed);
    }
    for (; decoded < sent.tx.size(); ++decoded) {
      if (!decoder.push(sent.tx[decoded])) continue;
      const vf::protocol::FrameView& f = decoder.frame();
      vf::protocol::FaultReport fr;
      vf::protocol::Telemetry tm;
      if (vf::protocol::decode_message(f, fr)) {
        ++res.reports;
        res.report_list.emplace_back(fr.code, fr.tick);
        if (static_cast<int>(fr.code) == expected && res.first_report_tick < 0 && fr.tick >= res.fault_start_tick) {
          res.first_report_tick = fr.tick;
        }
      } else if (vf::protocol::decode_message(f, tm)) {
        ++res.telemetry_frames;
        if (last_telemetry >= 0 && tm.tick != static_cast<std::uint32_t>(last_telemetry) + config.telemetry_decimation) {
          ++res.telemetry_gaps;
        }
        last_telemetry = tm.tick;
      }
    }
  }
  const auto& st = runtime->controller().state();
  res.latched = st.faults;
  res.final_reaction = static_cast<std::uint8_t>(st.reaction);
  res.link = link.faults().counters();

  auto fail = [&](const std::string& why) {
    res.passed = false;
    res.failures.push_back(why);
  };
  if (expected >= 0) {
    if (res.first_report_tick < 0) {
      fail("no FaultReport " + s.expect_fault + " after the fault started");
    } else if (s.report_within_s >= 0 &&
               static_cast<double>(res.first_report_tick - res.fault_start_tick) * dt > s.report_within_s + 1e-9) {
      fail("FaultReport " + s.expect_fault + " came " +
           std::to_string(static_cast<double>(res.first_report_tick - res.fault_start_tick) * dt) + " s after the fault");
    }
    if ((res.latched & (1U << expected)) == 0) fail(s.expect_fault + " is not latched at the end");
  }
  if (!s.expect_reaction.empty() && s.expect_reaction != vf::safety::reaction_name(st.reaction)) {
    fail(std::string("reaction is ") + vf::safety::reaction_name(st.reaction) + ", expected " + s.expect_reaction);
  }
  if (s.stop_within_s >= 0 && res.max_speed_after_stop_mps >= s.stop_speed_mps) {
    fail("speed " + std::to_string(res.max_speed_after_stop_mps) + " m/s after the stop deadline");
  }
  if (s.max_path_error_m >= 0 && res.max_path_error_m > s.max_path_error_m) {
    fail("path error " + std::to_string(res.max_path_error_m) + " m exceeds the bound");
  }
  if (s.expect_no_fault && ever_faulted) fail("a fault latched: " + std::to_string(res.latched));
  if (s.expect_no_telemetry_lost && (res.telemetry_gaps != 0 || runtime->link().counters().tx_dropped != 0)) {
    fail("telemetry lost: " + std::to_string(res.telemetry_gaps) + " gaps, " +
         std::to_string(runtime->link().counters().tx_dropped) + " frames dropped on send");
  }
  return res;
}

}  // namespace vfsim::faults
