// vflink: talk to a vfcore board (or vf_firmware_host) over its host link.
//   vflink monitor /dev/ttyACM0                 print decoded telemetry
//   vflink command /dev/ttyACM0 start           start | stop | tare | clear-fault
//   vflink param unix:/tmp/vf.sock c=0.005 c_tau=0.3
//   vflink upload /dev/pts/3 --kind curve --path sine.csv --c 0.005 --c-tau 0.3 --k-d 300
//   vflink measure /dev/pts/3 --point 0.01 0 0 --tangent 1 0 0
#include "option_checks.hpp"
#include "csv.hpp"
#include "input.hpp"
#include "link.hpp"
#include "param_args.hpp"

#include <vf/cli_parse.hpp>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <random>

namespace {

using namespace vf::protocol;

struct Common {
  std::string device;
  int baud = 115200;
  int timeout_ms = 1000;
  int resends = 2;
};

void add_common(CLI::App* cmd, Common& c) {
  cmd->add_option("device", c.device, "/dev/tty..., /dev/pts/N, unix:PATH, tcp:HOST:PORT, pty, ...")->required();
  cmd->add_option("--baud", c.baud, "baud rate of a tty")->capture_default_str()->check(vflink::integer_in(1, 100000000));
  cmd->add_option("--timeout-ms", c.timeout_ms, "wait this long for each answer")
      ->capture_default_str()
      ->check(vflink::integer_in(1, 600000));
  cmd->add_option("--resends", c.resends, "send a request this many more times when no answer comes")
      ->capture_default_str()
      ->check(vflink::integer_in(0, 100));
}

int open_or_fail(vflink::Link& link, const Common& c) {
  if (!link.open(c.device, c.baud)) {
    std::fprintf(stderr, "vflink: %s\n", link.error().c_str());
    return 2;
  }
  if (!link.peer().empty()) std::printf("link: %s\n", link.peer().c_str());
  // A fresh sequence per run: the firmware takes a frame with the id,
  // sequence and payload of the request it answered last for a resend of it,
  // so two runs sending the same request must not start at the same number.
  link.set_next_sequence(static_cast<std::uint16_t>(std::random_device{}()));
  link.set_resends(c.resends);
  return 0;
}

// A float option kept as text and read strictly after parsing (vflink::parse_finite_float).
struct FloatOption {
  std::string name;
  std::vector<std::string> text;
  float* values;
};

// Every float option read; false (after printing why) if one is not a finite float.
bool read_floats(const char* command, const std::vector<FloatOption>& options) {
  for (const FloatOption& o : options) {
    for (std::size_t i = 0; i < o.text.size(); ++i) {
      const std::string error = vflink::parse_finite_float(o.name, o.text[i], &o.values[i]);
      if (error.empty()) continue;
      std::fprintf(stderr, "vflink %s: %s\n", command, error.c_str());
      return false;
    }
  }
  return true;
}

int report(const char* what, const vflink::Answer& a) {
  std::printf("%s: %s\n", what, a.text().c_str());
  return a.ok() ? 0 : 1;
}

bool parse_command(const std::string& name, CommandCode* code) {
  if (name == "start") *code = CommandCode::Start;
  else if (name == "stop") *code = CommandCode::Stop;
  else if (name == "tare") *code = CommandCode::Tare;
  else if (name == "clear-fault") *code = CommandCode::ClearFault;
  else return false;
  return true;
}

bool parse_kind(const std::string& name, WireFixtureKind* kind) {
  static const std::pair<const char*, WireFixtureKind> kinds[] = {
      {"none", WireFixtureKind::None}, {"target", WireFixtureKind::Target}, {"curve", WireFixtureKind::Curve},
      {"plane", WireFixtureKind::Plane}, {"tube", WireFixtureKind::Tube},   {"cone", WireFixtureKind::Cone}};
  for (const auto& k : kinds) {
    if (name == k.first) {
      *kind = k.second;
      return true;
    }
  }
  return false;
}

}  // namespace

namespace {

int run(int argc, char** argv) {
  CLI::App app{"vflink: send and receive vfcore protocol frames on a serial link"};
  app.require_subcommand(1);

  Common mon;
  long count = 0;
  bool telemetry_only = false;
  int flush_ms = 300;
  auto* monitor = app.add_subcommand("monitor", "print every decoded frame (telemetry, faults, answers)");
  add_common(monitor, mon);
  monitor->add_option("--count", count, "stop after this many frames (0: never)")
      ->check(vflink::integer_in(0, 1000000000000LL));
  monitor->add_flag("--telemetry-only", telemetry_only, "print only Telemetry and FaultReport");
  monitor->add_option("--flush-ms", flush_ms, "discard what arrives this long after opening (buffered before)")
      ->capture_default_str()
      ->check(vflink::integer_in(0, 60000));

  Common cmdc;
  std::string command_name;
  auto* command = app.add_subcommand("command", "send start, stop, tare or clear-fault");
  add_common(command, cmdc);
  command->add_option("name", command_name, "start | stop | tare | clear-fault")->required();

  Common parc;
  std::vector<std::string> assignments;
  auto* param = app.add_subcommand("param", "set parameters, e.g. c=0.005 c_tau=0.3 (all or nothing)");
  add_common(param, parc);
  param->add_option("assignments", assignments, "name=value ...")->required();

  Common upc;
  std::string kind_name = "curve", path_file;
  // Floats are read as text, then strictly (read_floats): CLI11 would take "nan" and "1e39".
  std::string c_text = "0.005", c_tau_text = "0.3", k_d_text = "0", v_max_text = "-1", radius_text = "0.0017",
              epsilon_text = "0.000425";
  std::vector<std::string> target_text{"0", "0", "0"};
  bool start_after = false;
  auto* upload = app.add_subcommand("upload", "upload a one-segment task (curve, tube, target, none)");
  add_common(upload, upc);
  upload->add_option("--kind", kind_name, "none | target | curve | tube")->capture_default_str();
  upload->add_option("--path", path_file, "CSV with the header x,y,z, then path vertices in metres (curve, tube)");
  upload->add_option("--c", c_text, "admittance c, (m/s)/N")->capture_default_str();
  upload->add_option("--c-tau", c_tau_text, "c_tau")->capture_default_str();
  upload->add_option("--k-d", k_d_text, "k_d, 1/m")->capture_default_str();
  upload->add_option("--v-max", v_max_text, "v_max, m/s (negative: none)")->capture_default_str();
  upload->add_option("--radius", radius_text, "tube radius, m")->capture_default_str();
  upload->add_option("--epsilon", epsilon_text, "tube band epsilon, m")->capture_default_str();
  upload->add_option("--target", target_text, "target x_t, m")->expected(3);
  upload->add_flag("--start", start_after, "send start after the commit");

  Common mec;
  std::vector<std::string> point_text{"0", "0", "0"}, tangent_text{"1", "0", "0"};
  bool pixels = false;
  std::string half_width_text = "-1";
  std::uint32_t msg_seq = 0;
  auto* measure = app.add_subcommand("measure", "send one tracker measurement");
  add_common(measure, mec);
  measure->add_option("--point", point_text, "path point (m, or px with --pixels)")->expected(3);
  measure->add_option("--tangent", tangent_text, "unit tangent")->expected(3);
  measure->add_flag("--pixels", pixels, "the point is in image pixels (needs a camera calibration)");
  measure->add_option("--half-width", half_width_text, "tube half-width (negative: none)");
  measure->add_option("--sequence", msg_seq, "tracker frame number")->check(vflink::integer_in(0, 4294967295LL));

  VF_CLI_PARSE(app, argc, argv)
  vflink::Link link;

  if (monitor->parsed()) {
    if (const int rc = open_or_fail(link, mon)) return rc;
    // What the link and the firmware's queue held before the monitor started
    // is seconds old when nothing read it: it arrives first and is dropped.
    const vflink::Flushed stale = vflink::flush_stale(link, flush_ms);
    if (stale.frames != 0) {
      std::fprintf(stderr, "vflink monitor: discarded %zu frames buffered before it started%s\n", stale.frames,
                   stale.describe().c_str());
    }
    vflink::FrameAge age;
    long seen = 0;
    while (link.up() && (count == 0 || seen < count)) {
      for (const vflink::Frame& f : link.receive(1000)) {
        const bool wanted = !telemetry_only || f.id == static_cast<std::uint8_t>(MessageId::Telemetry) ||
                            f.id == static_cast<std::uint8_t>(MessageId::FaultReport);
        const std::string age_text = age.observe(f, std::chrono::steady_clock::now());
        if (!wanted) continue;
        std::printf("%s%s\n", age_text.c_str(), vflink::describe(f).c_str());
        std::fflush(stdout);
        if (count != 0 && ++seen >= count) break;
      }
    }
    std::fprintf(stderr, "frames ok=%u dropped=%u lost=%u\n", link.counters().frames_ok,
                 link.counters().dropped(), link.sequence_counters().lost);
    return 0;
  }
  if (command->parsed()) {
    CommandCode code{};
    if (!parse_command(command_name, &code)) {
      std::fprintf(stderr, "vflink command: '%s' is not start, stop, tare or clear-fault\n", command_name.c_str());
      return 2;
    }
    if (const int rc = open_or_fail(link, cmdc)) return rc;
    Command m;
    m.command = static_cast<std::uint8_t>(code);
    return report(command_name.c_str(), link.request(m, cmdc.timeout_ms));
  }
  if (param->parsed()) {
    ParamSet m;
    for (const std::string& a : assignments) {
      if (m.count >= kMaxParamsPerMessage) {
        std::fprintf(stderr, "vflink param: at most %zu at once\n", kMaxParamsPerMessage);
        return 2;
      }
      const std::string problem = vflink::parse_param_assignment(a, &m.entries[m.count]);
      if (!problem.empty()) {
        std::fprintf(stderr, "vflink param: %s\n", problem.c_str());
        return 2;
      }
      ++m.count;
    }
    if (const int rc = open_or_fail(link, parc)) return rc;
    return report("param", link.request(m, parc.timeout_ms));
  }
  if (upload->parsed()) {
    WireFixtureKind kind{};
    if (!parse_kind(kind_name, &kind)) {
      std::fprintf(stderr, "vflink upload: unknown --kind '%s'\n", kind_name.c_str());
      return 2;
    }
    float c = 0, c_tau = 0, k_d = 0, v_max = 0, radius = 0, epsilon = 0, target[3] = {0, 0, 0};
    if (!read_floats("upload", {{"--c", {c_text}, &c},
                                {"--c-tau", {c_tau_text}, &c_tau},
                                {"--k-d", {k_d_text}, &k_d},
                                {"--v-max", {v_max_text}, &v_max},
                                {"--radius", {radius_text}, &radius},
                                {"--epsilon", {epsilon_text}, &epsilon},
                                {"--target", target_text, target}}))
      return 2;
    std::vector<std::array<float, 3>> path;
    if (!path_file.empty()) {
      std::ifstream in(path_file);
      if (!in) {
        std::fprintf(stderr, "vflink upload: %s: cannot open\n", path_file.c_str());
        return 2;
      }
      try {
        path = vflink::read_path_csv(in, path_file);
      } catch (const vfsim::CsvError& e) {
        std::fprintf(stderr, "vflink upload: %s\n", e.what());
        return 2;
      }
    }
    const std::string too_big = vflink::check_task_size(1, path.size());
    if (!too_big.empty()) {
      std::fprintf(stderr, "vflink upload: %s: %s\n", path_file.c_str(), too_big.c_str());
      return 2;
    }
    WireSegment seg;
    seg.kind = static_cast<std::uint8_t>(kind);
    seg.c_tau = c_tau;
    seg.k_d = k_d;
    for (int i = 0; i < 3; ++i) seg.target[i] = target[i];
    seg.geometry[0] = radius;
    seg.geometry[1] = epsilon;
    const std::size_t n = path.size();
    std::unique_ptr<float[][3]> vertices(new float[n == 0 ? 1 : n][3]);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t k = 0; k < 3; ++k) vertices[i][k] = path[i][k];
    }
    TaskPlan plan;
    plan.header.task_id = 1;
    plan.header.segment_count = 1;
    plan.header.vertex_count = static_cast<std::uint16_t>(n);
    plan.header.c = c;
    plan.header.v_max = v_max;
    plan.segments = &seg;
    plan.vertices = vertices.get();
    if (const int rc = open_or_fail(link, upc)) return rc;
    std::string failed;
    const vflink::Answer a = vflink::upload_task(link, plan, upc.timeout_ms, &failed);
    if (!a.ok()) {
      std::printf("upload: %s at %s\n", a.text().c_str(), failed.c_str());
      return 1;
    }
    std::printf("upload: ack (%zu vertices, %zu frames)\n", n, task_part_count(plan));
    if (!start_after) return 0;
    Command s;
    s.command = static_cast<std::uint8_t>(CommandCode::Start);
    return report("start", link.request(s, upc.timeout_ms));
  }
  if (measure->parsed()) {
    float point[3] = {0, 0, 0}, tangent[3] = {0, 0, 0}, half_width = 0;
    if (!read_floats("measure",
                     {{"--point", point_text, point}, {"--tangent", tangent_text, tangent},
                      {"--half-width", {half_width_text}, &half_width}}))
      return 2;
    if (const int rc = open_or_fail(link, mec)) return rc;
    TrackerMeasurement m;
    m.sequence = msg_seq;
    m.frame = static_cast<std::uint8_t>(pixels ? MeasurementFrame::Pixels : MeasurementFrame::Base);
    for (std::size_t i = 0; i < 3; ++i) {
      m.point[i] = point[i];
      m.tangent[i] = tangent[i];
    }
    if (half_width >= 0) {
      m.flags = kHasHalfWidth;
      m.half_width = half_width;
    }
    if (!link.send(m)) return report("measure", vflink::Answer{vflink::Answer::Kind::LinkDown, {}});
    // Only a refusal is answered; wait briefly for one.
    for (const vflink::Frame& f : link.receive(mec.timeout_ms / 4)) {
      Nack nack;
      if (f.as(nack) && nack.acked_id == static_cast<std::uint8_t>(MessageId::TrackerMeasurement)) {
        std::printf("measure: %s\n", vflink::describe(f).c_str());
        return 1;
      }
    }
    std::printf("measure: sent\n");
    return 0;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return vf::cli::run_reporting_errors("vflink", [&] { return run(argc, argv); });
}
