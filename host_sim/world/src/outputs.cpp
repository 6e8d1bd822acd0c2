#include "vfsim/world/outputs.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iomanip>
#include <sstream>

namespace vfsim::world {

namespace {
std::string num(double x) {
  if (!std::isfinite(x)) return "null";
  std::ostringstream o;
  o << std::setprecision(10) << x;
  return o.str();
}
}  // namespace

std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') { o += '\\'; o += c; }
    else if (c == '\n') o += "\\n";
    else if (static_cast<unsigned char>(c) < 0x20) { char b[8]; std::snprintf(b, sizeof b, "\\u%04x", c); o += b; }
    else o += c;
  }
  return o + "\"";
}

std::string format_metric(double x, int fixed_digits) {
  if (!std::isfinite(x)) return "n/a";
  std::ostringstream o;
  if (fixed_digits >= 0) o << std::fixed << std::setprecision(fixed_digits);
  o << x;
  return o.str();
}

void write_trace_header(std::ostream& f) {
  f << "condition,subject,trial,t_s,tip_x_m,tip_y_m,enc_x_m,enc_y_m,f_hand_x_N,f_hand_y_N,f_meas_x_N,f_meas_y_N,"
       "v_cmd_x_m_s,v_cmd_y_m_s,v_x_m_s,v_y_m_s,duty_x,duty_y,vision_error_px,true_error_m,path_x_m,path_y_m,"
       "half_width_px,c_tau_eff,mode,faults,phase\n";
}

void write_trace_row(std::ostream& f, const std::string& condition, int subject, int trial, const TraceRow& t) {
  f << (condition.empty() ? "-" : condition) << ',' << subject << ',' << trial << ',' << t.t_s << ','
      << t.tip_x_m << ',' << t.tip_y_m << ',' << t.enc_x_m << ',' << t.enc_y_m << ',' << t.f_hand_x_N << ','
      << t.f_hand_y_N << ',' << t.f_meas_x_N << ',' << t.f_meas_y_N << ',' << t.v_cmd_x_m_s << ','
      << t.v_cmd_y_m_s << ',' << t.v_x_m_s << ',' << t.v_y_m_s << ',' << t.duty_x << ',' << t.duty_y << ','
      << t.vision_error_px << ',' << t.true_error_m << ',' << t.path_x_m << ',' << t.path_y_m << ','
      << t.half_width_px << ',' << t.c_tau_eff << ',' << t.mode << ',' << t.faults << ',' << t.phase << '\n';
}

namespace {
void metrics_json(std::ostream& out, const RunMetrics& m, const char* indent) {
  out << indent << "\"mean_error_px\": " << num(m.mean_error_px) << ",\n"
      << indent << "\"max_error_px\": " << num(m.max_error_px) << ",\n"
      << indent << "\"mean_error_m\": " << num(m.mean_error_m) << ",\n"
      << indent << "\"mean_error_px_no_reversals\": " << num(m.mean_error_px_no_reversals) << ",\n"
      << indent << "\"true_mean_error_m\": " << num(m.true_mean_error_m) << ",\n"
      << indent << "\"true_max_error_m\": " << num(m.true_max_error_m) << ",\n"
      << indent << "\"true_mean_error_px\": " << num(m.true_mean_error_px) << ",\n"
      << indent << "\"time_s\": " << num(m.time_s) << ",\n"
      << indent << "\"completed\": " << (m.completed ? "true" : "false") << ",\n"
      << indent << "\"reached_target\": " << (m.reached_target ? "true" : "false") << ",\n"
      << indent << "\"exits\": " << m.exits << ",\n"
      << indent << "\"faults\": " << m.faults << ",\n"
      << indent << "\"fault_bits\": " << m.fault_bits << ",\n"
      << indent << "\"avoidance_time_s\": " << num(m.avoidance_time_s) << ",\n"
      << indent << "\"path_time_s\": " << num(m.path_time_s) << ",\n"
      << indent << "\"obstacle_intrusion_m\": " << num(m.obstacle_intrusion_m) << ",\n"
      << indent << "\"time_after_switch_s\": " << num(m.time_after_switch_s) << ",\n"
      << indent << "\"late_mean_error_px\": " << num(m.late_mean_error_px) << ",\n"
      << indent << "\"frames\": " << m.frames << ",\n"
      << indent << "\"frames_dropped\": " << m.frames_dropped << ",\n"
      << indent << "\"failure\": " << (m.failure.empty() ? "null" : json_string(m.failure)) << ",\n"
      << indent << "\"trace_sha256\": " << (m.trace_sha256.empty() ? "null" : json_string(m.trace_sha256)) << ",\n"
      << indent << "\"telemetry_sha256\": " << (m.telemetry_sha256.empty() ? "null" : json_string(m.telemetry_sha256)) << "\n";
}
}  // namespace

void write_summary_json(std::ostream& out, const Scenario& s, const StudyResult& study) {
  out << "{\n  \"scenario\": " << json_string(s.name) << ",\n  \"file\": " << json_string(s.file)
      << ",\n  \"paper_section\": " << json_string(s.paper_section) << ",\n  \"seed\": " << s.seed
      << ",\n  \"controller\": " << (s.controller.loop == ControlLoop::Runtime ? "\"runtime\"" : "\"interim\"") << ",\n";
  // Top level: the first run (a single-run scenario has only that one).
  const RunResult* first = nullptr;
  for (const auto& c : study.conditions)
    if (!c.runs.empty()) { first = &c.runs.front(); break; }
  if (first != nullptr) metrics_json(out, first->metrics, "  ");
  out << "  ,\"simulated_s\": " << num(study.simulated_s) << ",\n  \"wall_s\": " << num(study.wall_s)
      << ",\n  \"conditions\": [\n";
  for (std::size_t i = 0; i < study.conditions.size(); ++i) {
    const ConditionResult& c = study.conditions[i];
    out << "    {\"condition\": " << json_string(c.label) << ", \"sweep\": " << json_string(s.study.sweep_key)
        << ", \"runs\": " << c.runs.size() << ",\n     \"mean\": {";
    bool firstm = true;
    for (const auto& [k, v] : c.mean) { out << (firstm ? "" : ", ") << json_string(k) << ": " << num(v); firstm = false; }
    out << "},\n     \"subject_sd\": {";
    firstm = true;
    for (const auto& [k, v] : c.subject_sd) { out << (firstm ? "" : ", ") << json_string(k) << ": " << num(v); firstm = false; }
    out << "},\n     \"completed\": ";
    int completed = 0;
    for (const auto& r : c.runs) completed += r.metrics.completed ? 1 : 0;
    out << completed << ", \"exits\": ";
    std::int64_t exits = 0;
    for (const auto& r : c.runs) exits += r.metrics.exits;
    out << exits << ", \"max_obstacle_intrusion_m\": ";
    double intr = std::nan("");  // null with no obstacle
    for (const auto& r : c.runs)
      if (std::isfinite(r.metrics.obstacle_intrusion_m) && !(intr >= r.metrics.obstacle_intrusion_m))
        intr = r.metrics.obstacle_intrusion_m;
    out << num(intr) << "}" << (i + 1 < study.conditions.size() ? "," : "") << "\n";
  }
  out << "  ],\n  \"ttests\": [\n";
  for (std::size_t i = 0; i < study.ttests.size(); ++i) {
    const TTestRow& t = study.ttests[i];
    out << "    {\"a\": " << json_string(t.a) << ", \"b\": " << json_string(t.b) << ", \"metric\": "
        << json_string(t.metric) << ", \"t\": " << num(t.t) << ", \"dof\": " << num(t.dof)
        << ", \"p_one_sided\": " << num(t.p_one_sided) << "}" << (i + 1 < study.ttests.size() ? "," : "") << "\n";
  }
  out << "  ],\n  \"paper\": [\n";
  for (std::size_t i = 0; i < s.paper.size(); ++i) {
    out << "    {\"condition\": " << json_string(s.paper[i].condition);
    for (const auto& [k, v] : s.paper[i].metrics) out << ", " << json_string(k) << ": " << num(v);
    out << "}" << (i + 1 < s.paper.size() ? "," : "") << "\n";
  }
  out << "  ]\n}\n";
}

bool render_plots(const std::string& dir, std::string* why) {
  // Debian's python3 has python3-matplotlib; a python3 earlier on PATH may not.
  const std::string cmd = "/usr/bin/python3 '" VFSIM_PLOT_SCRIPT "' '" + dir + "' > '" + dir + "/plots.log' 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    if (why != nullptr) *why = "plot script failed (see " + dir + "/plots.log)";
    return false;
  }
  return true;
}

}  // namespace vfsim::world
