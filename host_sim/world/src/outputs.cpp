#include "vfsim/world/outputs.hpp"

#include <vf/guidance.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <utility>
#include <vector>

namespace vfsim::world {

namespace {
nlohmann::json number(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }
nlohmann::json text_or_null(const std::string& x) { return x.empty() ? nlohmann::json(nullptr) : nlohmann::json(x); }
}  // namespace

std::string format_metric(double x, int fixed_digits) {
  if (!std::isfinite(x)) return "n/a";
  std::ostringstream o;
  if (fixed_digits >= 0) o << std::fixed << std::setprecision(fixed_digits);
  o << x;
  return o.str();
}

// Every numeric column has its unit in its name (duty: a fraction of full
// drive, -1 to 1; c_tau_eff: the paper's ratio); mode and phase are names,
// as in vfsim law's output.
void write_trace_header(std::ostream& f) {
  f << "condition,subject,trial,t_s,tip_x_m,tip_y_m,enc_x_m,enc_y_m,f_hand_x_N,f_hand_y_N,f_meas_x_N,f_meas_y_N,"
       "v_cmd_x_m_s,v_cmd_y_m_s,v_x_m_s,v_y_m_s,duty_x_frac,duty_y_frac,vision_error_px,true_error_m,path_x_m,"
       "path_y_m,half_width_px,c_tau_eff,mode,fault_bits,phase\n";
}

void write_trace_row(std::ostream& f, const std::string& condition, int subject, int trial, const TraceRow& t) {
  f << (condition.empty() ? "-" : condition) << ',' << subject << ',' << trial << ',' << t.t_s << ','
      << t.tip_x_m << ',' << t.tip_y_m << ',' << t.enc_x_m << ',' << t.enc_y_m << ',' << t.f_hand_x_N << ','
      << t.f_hand_y_N << ',' << t.f_meas_x_N << ',' << t.f_meas_y_N << ',' << t.v_cmd_x_m_s << ','
      << t.v_cmd_y_m_s << ',' << t.v_x_m_s << ',' << t.v_y_m_s << ',' << t.duty_x << ',' << t.duty_y << ','
      << t.vision_error_px << ',' << t.true_error_m << ',' << t.path_x_m << ',' << t.path_y_m << ','
      << t.half_width_px << ',' << t.c_tau_eff << ',' << vf::mode_name(static_cast<vf::Mode>(t.mode)) << ','
      << t.faults << ',' << (t.phase == 0 ? "tare" : "task") << '\n';
}

namespace {

const char* task_name(TaskSpec::Kind k) {
  switch (k) {
    case TaskSpec::Kind::Follow: return "follow";
    case TaskSpec::Kind::Avoid: return "avoid";
    case TaskSpec::Kind::Position: return "position";
  }
  return "?";
}

// The ground truth: to the printed path (true_*) or, in a position task,
// to the target (target_distance_*); the other is null.
nlohmann::json run_metrics_json(const Scenario& s, const RunMetrics& m) {
  const bool to_target = s.task.kind == TaskSpec::Kind::Position;
  const double none = std::nan("");
  nlohmann::json j;
  j["mean_error_px"] = number(m.mean_error_px);
  j["max_error_px"] = number(m.max_error_px);
  j["mean_error_m"] = number(m.mean_error_m);
  j["mean_error_px_no_reversals"] = number(m.mean_error_px_no_reversals);
  j["true_mean_error_m"] = number(to_target ? none : m.true_mean_error_m);
  j["true_max_error_m"] = number(to_target ? none : m.true_max_error_m);
  j["true_mean_error_px"] = number(to_target ? none : m.true_mean_error_px);
  j["target_distance_mean_m"] = number(to_target ? m.true_mean_error_m : none);
  j["target_distance_max_m"] = number(to_target ? m.true_max_error_m : none);
  j["target_distance_mean_px"] = number(to_target ? m.true_mean_error_px : none);
  j["time_s"] = number(m.time_s);
  j["completed"] = m.completed;
  j["reached_target"] = m.reached_target;
  j["exits"] = m.exits;
  j["faults"] = m.faults;
  j["fault_bits"] = m.fault_bits;
  j["avoidance_time_s"] = number(m.avoidance_time_s);
  j["path_time_s"] = number(m.path_time_s);
  j["obstacle_intrusion_m"] = number(m.obstacle_intrusion_m);
  j["time_after_switch_s"] = number(m.time_after_switch_s);
  j["late_mean_error_px"] = number(m.late_mean_error_px);
  j["frames"] = m.frames;
  j["frames_dropped"] = m.frames_dropped;
  j["failure"] = text_or_null(m.failure);
  j["trace_sha256"] = text_or_null(m.trace_sha256);
  j["telemetry_sha256"] = text_or_null(m.telemetry_sha256);
  return j;
}

// A condition's metric map (means, subject sds) under the reported names.
nlohmann::json metric_map_json(const Scenario& s, const std::map<std::string, double>& values) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, v] : values) j[reported_metric_name(s, k)] = number(v);
  // Both names are always there: the one that does not apply is null.
  for (const char* k : {"true_mean_error_px", "target_distance_mean_px"})
    if (!j.contains(k)) j[k] = nullptr;
  return j;
}

const char* fixture_name(FixtureChoice f) {
  switch (f) {
    case FixtureChoice::None: return "none";
    case FixtureChoice::CurveVision: return "curve";
    case FixtureChoice::Target: return "target";
    case FixtureChoice::Tube: return "tube";
    case FixtureChoice::Cone: return "cone";
    case FixtureChoice::CurveThenTarget: return "curve_then_target";
    case FixtureChoice::TubeThenCone: return "tube_then_cone";
  }
  return "?";
}

nlohmann::json xy(double x, double y) { return nlohmann::json::array({x, y}); }
// A point of the task: [x, y] in the task plane, [x, y, z] off it.
nlohmann::json task_point(const Scenario& s, const Vec3d& p) {
  return s.robot.planar ? xy(p.x(), p.y()) : nlohmann::json::array({p.x(), p.y(), p.z()});
}

// What the plots draw besides the trace: the regions of the fixture and
// the task, in metres.
nlohmann::json geometry_json(const Scenario& s) {
  const ControllerSpec& c = s.controller;
  nlohmann::json g;
  g["fixture"] = fixture_name(c.fixture);
  g["start_m"] = task_point(s, s.task.start_m);
  const bool target = s.task.kind == TaskSpec::Kind::Position;
  g["target_m"] = target ? task_point(s, s.task.target_m) : nlohmann::json(nullptr);
  g["obstacle"] = s.task.obstacle.radius_m > 0
                      ? nlohmann::json({{"center_m", xy(s.task.obstacle.center.x(), s.task.obstacle.center.y())},
                                        {"radius_m", s.task.obstacle.radius_m}})
                      : nlohmann::json(nullptr);
  const bool tube = c.fixture == FixtureChoice::Tube || c.fixture == FixtureChoice::TubeThenCone;
  g["tube_radius_m"] = tube ? nlohmann::json(c.tube_radius_m > 0 ? c.tube_radius_m : s.path.width_m / 2) : nlohmann::json(nullptr);
  g["cone"] = c.fixture == FixtureChoice::Cone
                  ? nlohmann::json({{"start_m", task_point(s, c.cone_start)},
                                    {"target_m", task_point(s, c.target)},
                                    {"alpha_deg", c.cone_alpha_deg}})
                  : nlohmann::json(nullptr);
  const bool switches = c.fixture == FixtureChoice::CurveThenTarget || c.fixture == FixtureChoice::TubeThenCone;
  const double rho = c.positioning.sphere_radius_m;
  g["switch_radius_m"] = switches ? nlohmann::json(c.switch_radius_m)
                                  : rho > 0 ? nlohmann::json(rho) : nlohmann::json(nullptr);
  return g;
}

}  // namespace

std::string reported_metric_name(const Scenario& s, const std::string& metric) {
  if (metric == "true_mean_error_px" && s.task.kind == TaskSpec::Kind::Position) return "target_distance_mean_px";
  return metric;
}

std::string condition_name(const Scenario& s, const ConditionResult& c) {
  if (s.study.sweep_key.empty()) return "run";
  if (s.study.sweep_key == "controller.positioning.scheme") {
    static const char* const names[] = {"free", "hard", "velocity", "acceleration"};
    const int i = static_cast<int>(c.value);
    if (i >= 0 && i < 4 && i == c.value) return names[i];
  }
  const std::string key = s.study.sweep_key.substr(s.study.sweep_key.rfind('.') + 1);
  return key + " = " + c.label;
}

int completed_runs(const ConditionResult& c) {
  int n = 0;
  for (const auto& r : c.runs) n += r.metrics.completed ? 1 : 0;
  return n;
}

nlohmann::json summary_json(const Scenario& s, const StudyResult& study) {
  nlohmann::json j;
  j["schema_version"] = kResultsSchemaVersion;
  j["scenario"] = s.name;
  j["file"] = s.file;
  j["paper_section"] = s.paper_section;
  j["seed"] = s.seed;
  j["controller"] = s.controller.loop == ControlLoop::Runtime ? "runtime" : "interim";
  j["camera"] = s.image_camera.kind == CameraKind::Image ? "image" : "model";
  j["task"] = task_name(s.task.kind);
  j["duration_s"] = s.duration_s;
  j["geometry"] = geometry_json(s);
  // Top level: the first run (a single-run scenario has only that one).
  for (const auto& c : study.conditions)
    if (!c.runs.empty()) {
      j.update(run_metrics_json(s, c.runs.front().metrics));
      break;
    }
  j["simulated_s"] = number(study.simulated_s);
  j["wall_s"] = number(study.wall_s);
  j["conditions"] = nlohmann::json::array();
  for (const ConditionResult& c : study.conditions) {
    nlohmann::json cj;
    cj["condition"] = c.label;
    cj["name"] = condition_name(s, c);
    cj["sweep"] = s.study.sweep_key;
    cj["runs"] = c.runs.size();
    cj["completed"] = completed_runs(c);
    cj["mean"] = metric_map_json(s, c.mean);
    cj["subject_sd"] = metric_map_json(s, c.subject_sd);
    std::int64_t exits = 0;
    double intrusion = std::nan("");  // null with no obstacle
    for (const auto& r : c.runs) {
      exits += r.metrics.exits;
      if (std::isfinite(r.metrics.obstacle_intrusion_m) && !(intrusion >= r.metrics.obstacle_intrusion_m))
        intrusion = r.metrics.obstacle_intrusion_m;
    }
    cj["exits"] = exits;
    cj["max_obstacle_intrusion_m"] = number(intrusion);
    cj["run_metrics"] = nlohmann::json::array();
    for (const auto& r : c.runs) {
      nlohmann::json rj = run_metrics_json(s, r.metrics);
      rj["subject"] = r.subject;
      rj["trial"] = r.trial;
      cj["run_metrics"].push_back(rj);
    }
    j["conditions"].push_back(cj);
  }
  j["ttests"] = nlohmann::json::array();
  for (const TTestRow& t : study.ttests)
    j["ttests"].push_back({{"a", t.a}, {"b", t.b}, {"metric", t.metric}, {"t", number(t.t)}, {"dof", number(t.dof)},
                           {"p_one_sided", number(t.p_one_sided)}, {"completed_only", t.completed_only},
                           {"direction_from_paper", t.direction_from_paper}});
  j["paper"] = nlohmann::json::array();
  for (const PaperRow& r : s.paper) {
    nlohmann::json rj;
    rj["condition"] = r.condition;
    rj["metrics"] = nlohmann::json::object();
    for (const auto& [k, v] : r.metrics) rj["metrics"][reported_metric_name(s, k)] = number(v);
    rj["upper_bounds"] = nlohmann::json::object();
    for (const auto& [k, v] : r.upper_bounds) rj["upper_bounds"][reported_metric_name(s, k)] = number(v);
    j["paper"].push_back(rj);
  }
  return j;
}

void write_summary_json(std::ostream& out, const Scenario& s, const StudyResult& study) {
  out << summary_json(s, study).dump(2) << "\n";
}

namespace {

// The type a schema key must have: n number, N number or null, b boolean,
// s string, S string or null, o object, a array.
bool has_type(const nlohmann::json& v, char type) {
  switch (type) {
    case 'n': return v.is_number();
    case 'N': return v.is_number() || v.is_null();
    case 'b': return v.is_boolean();
    case 's': return v.is_string();
    case 'S': return v.is_string() || v.is_null();
    case 'o': return v.is_object();
    case 'a': return v.is_array();
  }
  return false;
}

std::string check_keys(const nlohmann::json& j, const std::string& where,
                       const std::vector<std::pair<const char*, char>>& keys) {
  if (!j.is_object()) return where + ": not an object";
  for (const auto& [key, type] : keys) {
    if (!j.contains(key)) return where + "." + key + ": missing";
    if (!has_type(j.at(key), type)) return where + "." + key + ": wrong type (" + j.at(key).type_name() + ")";
  }
  return "";
}

// By value: no allocation outlives the call.
std::vector<std::pair<const char*, char>> run_keys() {
  return {
      {"mean_error_px", 'N'}, {"max_error_px", 'N'}, {"mean_error_m", 'N'}, {"mean_error_px_no_reversals", 'N'},
      {"true_mean_error_m", 'N'}, {"true_max_error_m", 'N'}, {"true_mean_error_px", 'N'},
      {"target_distance_mean_m", 'N'}, {"target_distance_max_m", 'N'}, {"target_distance_mean_px", 'N'},
      {"time_s", 'N'}, {"completed", 'b'}, {"reached_target", 'b'}, {"exits", 'n'}, {"faults", 'n'},
      {"fault_bits", 'n'}, {"avoidance_time_s", 'N'}, {"path_time_s", 'N'}, {"obstacle_intrusion_m", 'N'},
      {"time_after_switch_s", 'N'}, {"late_mean_error_px", 'N'}, {"frames", 'n'}, {"frames_dropped", 'n'},
      {"failure", 'S'}, {"trace_sha256", 'S'}, {"telemetry_sha256", 'S'}};
}

}  // namespace

std::string summary_schema_problem(const nlohmann::json& j) {
  std::string p = check_keys(j, "$", {{"schema_version", 'n'}, {"scenario", 's'}, {"file", 's'},
                                      {"paper_section", 's'}, {"seed", 'n'}, {"controller", 's'}, {"camera", 's'}, {"task", 's'},
                                      {"duration_s", 'n'}, {"geometry", 'o'}, {"simulated_s", 'N'}, {"wall_s", 'N'},
                                      {"conditions", 'a'}, {"ttests", 'a'}, {"paper", 'a'}});
  if (!p.empty()) return p;
  if (j.at("schema_version") != kResultsSchemaVersion) return "$.schema_version: not " + std::to_string(kResultsSchemaVersion);
  if (!j.at("conditions").empty() && !(p = check_keys(j, "$", run_keys())).empty()) return p;
  for (std::size_t i = 0; i < j.at("conditions").size(); ++i) {
    const nlohmann::json& c = j.at("conditions").at(i);
    const std::string w = "$.conditions[" + std::to_string(i) + "]";
    p = check_keys(c, w, {{"condition", 's'}, {"name", 's'}, {"sweep", 's'}, {"runs", 'n'}, {"completed", 'n'}, {"mean", 'o'},
                          {"subject_sd", 'o'}, {"exits", 'n'}, {"max_obstacle_intrusion_m", 'N'}, {"run_metrics", 'a'}});
    if (!p.empty()) return p;
    for (const char* map : {"mean", "subject_sd"})
      for (const auto& [k, v] : c.at(map).items())
        if (!has_type(v, 'N')) return w + "." + map + "." + k + ": wrong type (" + v.type_name() + ")";
    for (std::size_t r = 0; r < c.at("run_metrics").size(); ++r) {
      const std::string wr = w + ".run_metrics[" + std::to_string(r) + "]";
      if (!(p = check_keys(c.at("run_metrics").at(r), wr, run_keys())).empty()) return p;
      if (!(p = check_keys(c.at("run_metrics").at(r), wr, {{"subject", 'n'}, {"trial", 'n'}})).empty()) return p;
    }
  }
  for (std::size_t i = 0; i < j.at("ttests").size(); ++i) {
    p = check_keys(j.at("ttests").at(i), "$.ttests[" + std::to_string(i) + "]",
                   {{"a", 's'}, {"b", 's'}, {"metric", 's'}, {"t", 'N'}, {"dof", 'N'}, {"p_one_sided", 'N'},
                    {"completed_only", 'b'}, {"direction_from_paper", 'b'}});
    if (!p.empty()) return p;
  }
  for (std::size_t i = 0; i < j.at("paper").size(); ++i) {
    p = check_keys(j.at("paper").at(i), "$.paper[" + std::to_string(i) + "]",
                   {{"condition", 's'}, {"metrics", 'o'}, {"upper_bounds", 'o'}});
    if (!p.empty()) return p;
  }
  return "";
}

void remove_plots(const std::string& dir) {
  std::error_code ec;
  std::vector<std::filesystem::path> pngs;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec))
    if (entry.path().extension() == ".png") pngs.push_back(entry.path());
  for (const auto& p : pngs) std::filesystem::remove(p, ec);
}

bool render_plots(const std::string& dir, std::string* why) {
  remove_plots(dir);
  // Debian's python3 has python3-matplotlib; a python3 earlier on PATH may not.
  const std::string cmd = "/usr/bin/python3 '" VFSIM_PLOT_SCRIPT "' '" + dir + "' > '" + dir + "/plots.log' 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    if (why != nullptr) *why = "plot script failed (see " + dir + "/plots.log)";
    return false;
  }
  return true;
}

// Rows of cells as a Markdown table or aligned text.
void print_table(std::ostream& out, const std::vector<std::string>& head, const std::vector<std::vector<std::string>>& rows,
                 bool markdown) {
  if (markdown) {
    out << "|";
    for (const auto& h : head) out << " " << h << " |";
    out << "\n|";
    for (std::size_t i = 0; i < head.size(); ++i) out << "---|";
    out << "\n";
    for (const auto& r : rows) {
      out << "|";
      for (const auto& cell : r) out << " " << cell << " |";
      out << "\n";
    }
    return;
  }
  std::vector<std::size_t> w(head.size());
  for (std::size_t i = 0; i < head.size(); ++i) {
    w[i] = head[i].size();
    for (const auto& r : rows) w[i] = std::max(w[i], r[i].size());
  }
  for (std::size_t i = 0; i < head.size(); ++i) out << std::setw(static_cast<int>(w[i]) + 2) << head[i];
  out << "\n";
  for (const auto& r : rows) {
    for (std::size_t i = 0; i < r.size(); ++i) out << std::setw(static_cast<int>(w[i]) + 2) << r[i];
    out << "\n";
  }
}

}  // namespace vfsim::world
