#include "vfsim/world/runner.hpp"

#include "toml_reader.hpp"
#include "vfsim/world/child_process.hpp"
#include "vfsim/world/guided_path.hpp"
#include "vfsim/world/image_camera.hpp"
#include "vfsim/world/outputs.hpp"
#include "vfsim/world/path_driver.hpp"
#include "vfsim/world/runtime_controller.hpp"
#include "vfsim/world/sha256.hpp"
#include "vfsim/world/stats.hpp"
#include "vfsim/world/tracker_process.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace vfsim::world {

namespace {

// The controller's knowledge of its devices: the calibration a real
// installation would have measured.
ControllerSpec calibrated(const Scenario& s, const ForceSensor& sensor, const Curve& guided) {
  ControllerSpec c = s.controller;
  for (std::size_t i = 0; i < 3; ++i) {
    c.counts_per_m[i] = s.robot.axes[i].encoder_counts_per_m;
    c.peak_force_N[i] = s.robot.axes[i].peak_force_N();
  }
  c.force_calibration = sensor.calibration_matrix();
  // A planar task (III-A): only the in-plane force rows are calibrated, so
  // sensor noise and bias drift in z never move the unused axis.
  if (s.robot.planar) c.force_calibration.bottomRows<4>().setZero();
  c.force_zero_code = sensor.zero_code();
  c.force_sensor_to_base = sensor.sensor_to_base();
  c.camera = s.camera;
  // Path-based fixtures get the printed path in the base frame (the runtime's
  // "accumulated path" way); tubes default to the printed width.
  if (c.fixture == FixtureChoice::Tube || c.fixture == FixtureChoice::CurveThenTarget ||
      c.fixture == FixtureChoice::TubeThenCone)
    c.path_m = guided.vertices3();
  if (!guided.empty()) c.target_s_m = guided.closest3(c.target).s_m;
  // Progress is judged on the task's scale: a micro path of 1.2 mm (Table V)
  // advances by less than 0.5 mm in 10 s.
  c.stall_progress_m = std::min(c.stall_progress_m, 0.05 * guided.length_m());
  if (c.tube_radius_m <= 0) c.tube_radius_m = 0.5 * s.path.width_m;
  return c;
}

// The followed path up to the target's closest point, then on to the target
// where it lies farther than kOffRoute_m from there.
Curve along_path_to(const Curve& guided, const Vec3d& target) {
  constexpr double kOffRoute_m = 1e-6;
  const CurvePoint cp = guided.closest3(target);
  std::vector<Vec3d> v = guided.slice(0, cp.s_m).vertices3();
  if (cp.distance_m > kOffRoute_m) v.push_back(target);
  return Curve::spatial(std::move(v));
}

// Where the operator wants the tool to go: the followed path, a detour
// round the obstacle, or (a position task) straight to the target or along
// the path up to it (III-G) and on to the target itself where it lies off
// the followed path (a target at a rounded corner).
Curve operator_route(const Scenario& s, const Curve& path, const Curve& guided, RouteEnd* end, double* leave_s,
                     double* rejoin_s) {
  *end = RouteEnd::Pass;
  if (s.task.kind == TaskSpec::Kind::Avoid)
    return detour_around(path, s.task.obstacle, s.task.obstacle_clearance_m, leave_s, rejoin_s);
  if (s.task.kind != TaskSpec::Kind::Position) return guided;
  *end = RouteEnd::Stop;
  return s.task.along_path ? along_path_to(guided, s.task.target_m) : Curve::line(s.task.start_m, s.task.target_m);
}

LearnedGain learned_gain(const ControllerSpec& c) {
  LearnedGain g;
  g.c = c.c;
  g.s1 = c.s1;
  g.s2 = c.s2;
  g.kappa = c.kappa;
  g.v_max = c.v_max;
  return g;
}

// Motor reversals, for the "without the reversal peaks" mean of III-B.
constexpr double kReversalSpeed_m_per_s = 2e-6;
constexpr double kReversalWindow_s = 0.25;

// The task's vision errors in tick order (NaN: no measurement of the path
// yet), for the mean over the second half of the task, whose start is known
// only when the run ends. Past one chunk they go to an unnamed temporary
// file, so that a long run does not hold them in memory.
class VisionErrorLog {
 public:
  VisionErrorLog() { chunk_.reserve(kChunk); }
  // False when the temporary file cannot be made or written.
  bool push(float error_px) {
    chunk_.push_back(error_px);
    ++size_;
    return chunk_.size() < kChunk || spill();
  }
  std::int64_t size() const { return size_; }
  // Calls visit(error_px) for each error from index `first` on, in order;
  // false when the temporary file cannot be read.
  template <class Visit>
  bool visit_from(std::int64_t first, Visit visit) {
    if (first < spilled_) {
      if (std::fseek(file_.get(), static_cast<long>(first) * static_cast<long>(sizeof(float)), SEEK_SET) != 0)
        return false;
      std::vector<float> buffer(kChunk);
      for (std::int64_t left = spilled_ - first; left > 0;) {
        const auto n = static_cast<std::size_t>(std::min<std::int64_t>(left, static_cast<std::int64_t>(kChunk)));
        if (std::fread(buffer.data(), sizeof(float), n, file_.get()) != n) return false;
        for (std::size_t i = 0; i < n; ++i) visit(buffer[i]);
        left -= static_cast<std::int64_t>(n);
      }
    }
    for (auto i = static_cast<std::size_t>(std::max<std::int64_t>(0, first - spilled_)); i < chunk_.size(); ++i)
      visit(chunk_[i]);
    return true;
  }

 private:
  bool spill() {
    if (!file_) file_.reset(std::tmpfile());
    if (!file_ || std::fwrite(chunk_.data(), sizeof(float), chunk_.size(), file_.get()) != chunk_.size()) return false;
    spilled_ += static_cast<std::int64_t>(chunk_.size());
    chunk_.clear();
    return true;
  }
  static constexpr std::size_t kChunk = std::size_t{1} << 16;  // 256 KiB of floats
  struct Close {
    void operator()(std::FILE* f) const { (void)std::fclose(f); }
  };
  std::vector<float> chunk_;
  std::unique_ptr<std::FILE, Close> file_;
  std::int64_t size_ = 0;
  std::int64_t spilled_ = 0;
};

// A first-in first-out queue in one allocation, grown only when full (a
// std::deque allocates as it goes, once every few hundred ticks here).
template <class T>
class Fifo {
 public:
  explicit Fifo(std::size_t capacity) : items_(std::max<std::size_t>(capacity, 1)) {}
  bool empty() const { return size_ == 0; }
  const T& front() const { return items_[head_]; }
  void pop_front() {
    head_ = (head_ + 1) % items_.size();
    --size_;
  }
  void push_back(const T& item) {
    if (size_ == items_.size()) {
      std::vector<T> grown(2 * items_.size());
      for (std::size_t i = 0; i < size_; ++i) grown[i] = items_[(head_ + i) % items_.size()];
      items_.swap(grown);
      head_ = 0;
    }
    items_[(head_ + size_) % items_.size()] = item;
    ++size_;
  }

 private:
  std::vector<T> items_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

// The mean vision error away from motor reversals (+-kReversalWindow_s
// around one), over the task's ticks in order. A tick is settled once no
// reversal still to come can be within the window of it, so only the
// window's ticks and reversals are held.
class ReversalFreeMean {
 public:
  explicit ReversalFreeMean(double dt)
      : dt_(dt),
        delay_ticks_(static_cast<std::int64_t>(std::ceil(kReversalWindow_s / dt)) + 2),
        // Two axes, each reversing at most once a tick, over the window and the delay.
        reversals_(static_cast<std::size_t>(4 * delay_ticks_)),
        pending_(static_cast<std::size_t>(delay_ticks_ + 1)) {}
  void add_reversal(double t_task) { reversals_.push_back(t_task); }
  // The error of task tick `index` (ticks come in order, after their reversals).
  void add_tick(std::int64_t index, float error_px) {
    pending_.push_back({index, error_px});
    while (!pending_.empty() && index - pending_.front().index >= delay_ticks_) settle();
  }
  // Settles the rest (every reversal is known) and returns the mean, or NaN
  // when every tick was near a reversal.
  double finish() {
    while (!pending_.empty()) settle();
    return n_ > 0 ? sum_ / static_cast<double>(n_) : std::nan("");
  }

 private:
  struct Tick {
    std::int64_t index;
    float error_px;
  };
  void settle() {
    const Tick tick = pending_.front();
    pending_.pop_front();
    const double ti = static_cast<double>(tick.index) * dt_;
    while (!reversals_.empty() && reversals_.front() < ti - kReversalWindow_s) reversals_.pop_front();
    const bool near = !reversals_.empty() && std::fabs(reversals_.front() - ti) <= kReversalWindow_s;
    if (!near) {
      if (!std::isnan(tick.error_px)) sum_ += static_cast<double>(tick.error_px);
      ++n_;
    }
  }
  double dt_;
  std::int64_t delay_ticks_;
  Fifo<double> reversals_;
  Fifo<Tick> pending_;
  double sum_ = 0;
  std::int64_t n_ = 0;
};

std::string trace_part_path(const std::string& trace_csv, std::size_t job) {
  return trace_csv + ".part" + std::to_string(job);
}

// The parts of a streamed trace, removed however the study ends.
struct TraceParts {
  std::string trace_csv;
  std::size_t count = 0;
  ~TraceParts() {
    if (trace_csv.empty()) return;
    std::error_code ec;
    for (std::size_t j = 0; j < count; ++j) std::filesystem::remove(trace_part_path(trace_csv, j), ec);
  }
  // trace.csv: the header, then each run's rows in run order (each part
  // removed once copied, so the disk holds about one trace at a time).
  void join() const {
    std::ofstream out(trace_csv, std::ios::binary);
    write_trace_header(out);
    for (std::size_t j = 0; j < count; ++j) {
      const std::string path = trace_part_path(trace_csv, j);
      {
        std::ifstream part(path, std::ios::binary);
        if (part && part.peek() != std::ifstream::traits_type::eof()) out << part.rdbuf();
      }
      std::error_code ec;
      std::filesystem::remove(path, ec);
    }
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + trace_csv);
  }
};

}  // namespace

std::uint64_t projected_trace_bytes(const Scenario& s) {
  const double rows_per_run = std::ceil((s.tare_s + s.duration_s) * s.tick_hz);
  double runs = 0;
  if (s.output.trace != OutputSpec::Trace::None) {
    const double conditions = s.study.sweep_key.empty() ? 1.0 : static_cast<double>(s.study.sweep_values.size());
    runs = s.output.trace == OutputSpec::Trace::First
               ? conditions
               : conditions * static_cast<double>(s.study.subjects) * static_cast<double>(s.study.trials);
  }
  return static_cast<std::uint64_t>(std::min(runs * rows_per_run * static_cast<double>(kTraceRowBytes), 1e19));
}

std::string trace_size_problem(const Scenario& s) {
  const std::uint64_t bytes = projected_trace_bytes(s);
  if (bytes <= kMaxTraceBytes) return "";
  std::ostringstream msg;
  msg << s.file << ": [scenario] duration_s = " << s.duration_s << " (with tare_s = " << s.tare_s
      << ", tick_hz = " << s.tick_hz << " and [output] trace = \""
      << (s.output.trace == OutputSpec::Trace::All ? "all" : "first") << "\"): trace.csv could reach "
      << std::setprecision(3) << static_cast<double>(bytes) / 1e9 << " GB, over the limit of "
      << static_cast<double>(kMaxTraceBytes) / 1e9
      << " GB; shorten duration_s, or set [output] trace = \"first\" or \"none\"";
  return msg.str();
}

double RunMetrics::metric(const std::string& name) const {
  if (name == "mean_error_px") return mean_error_px;
  if (name == "max_error_px") return max_error_px;
  if (name == "mean_error_m") return mean_error_m;
  if (name == "time_s") return time_s;
  if (name == "avoidance_time_s") return avoidance_time_s;
  if (name == "path_time_s") return path_time_s;
  if (name == "mean_error_px_no_reversals") return mean_error_px_no_reversals;
  if (name == "true_mean_error_px") return true_mean_error_px;
  if (name == "time_after_switch_s") return time_after_switch_s;
  if (name == "late_mean_error_px") return late_mean_error_px;
  return std::nan("");
}

RunResult run_once(const Scenario& s, int subject, int trial, const RunOptions& opt) {
  RunResult result;
  result.subject = subject;
  result.trial = trial;
  RunMetrics& m = result.metrics;
  const double dt = 1.0 / s.tick_hz;
  const auto sub = static_cast<std::uint64_t>(subject);
  const auto tri = static_cast<std::uint64_t>(trial);

  const Curve path = s.path.build();
  // What the tracker measures and the fixture follows: the printed path with
  // its corners rounded (guided_path.hpp); the printed path itself when it
  // has none. The true error is to the printed path.
  const Curve guided = guided_path(path, followed_corner_radius_m(s));
  const bool rounded = guided.size() != path.size();
  const Vec3d start = s.task.start_m;
  Robot robot(s.robot, start);
  // A hard cone: the tool should never leave it (exits), as for a hard tube.
  const bool hard_cone = s.controller.fixture == FixtureChoice::Cone && s.controller.c_tau == 0;
  const Vec3d cone_axis = (s.controller.target - s.controller.cone_start).normalized();
  const double cone_tan = std::tan(s.controller.cone_alpha_deg * 3.14159265358979323846 / 180.0);
  // The boundary layer the controller's cone is built with (its default when unset).
  const double cone_epsilon_m = make_fixture_config(s.controller).cone.epsilon_m;
  double switch_time = -1;
  double stalled_at = -1;  // task time of the runtime's first no-progress notice
  ForceSensor sensor(s.force_sensor, derive_seed(s.seed, "force_sensor", sub, tri));
  Camera camera(camera_model_params(s), derive_seed(s.seed, "camera", sub, tri));
  const std::unique_ptr<ImageCamera> image = make_image_camera(s, derive_seed(s.seed, "camera", sub, tri));
  const ControllerSpec ccfg = calibrated(s, sensor, guided);
  std::unique_ptr<ControllerUnderTest> controller_owner;
  try {
    if (opt.make_controller)
      controller_owner = opt.make_controller(ccfg, s);
    else
      controller_owner = std::make_unique<RuntimeController>(ccfg, s.tick_hz, s.tare_s, opt.hash_trace);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(s.file + ": [controller]: " + e.what());
  }
  ControllerUnderTest& controller = *controller_owner;
  std::unique_ptr<TrackerProcess> tracker;
  if (!opt.tracker_vftrack.empty()) {
    const std::string problem = tracker_process_problem(s);
    if (!problem.empty()) throw ConfigError(s.file + ": --tracker process: " + problem);
    try {
      tracker = std::make_unique<TrackerProcess>(
          TrackerProcessOptions{opt.tracker_vftrack, s.file, derive_seed(s.seed, "camera", sub, tri), 5.0});
    } catch (const std::runtime_error& e) {
      m.failure = e.what();
      return result;
    }
  }

  // The person's route and task. A person's push changes far slower than
  // the control tick (tremor is 8-12 Hz): it is recomputed every
  // operator_stride ticks (at about 500 Hz) and held in between.
  const auto operator_stride = static_cast<std::int64_t>(std::max(1.0, std::floor(s.tick_hz / 500.0)));
  std::unique_ptr<HumanOperator> human;
  std::unique_ptr<PathDriver> path_driver;  // the autonomous operator off the task plane
  double leave_s = 0, rejoin_s = 0;
  RouteEnd end = RouteEnd::Pass;
  if (s.op.kind == OperatorSpec::Kind::Human) {
    Curve route = operator_route(s, path, guided, &end, &leave_s, &rejoin_s);
    OperatorParams person = s.op.human;
    const bool stops_itself = s.controller.positioning.sphere_radius_m > 0 &&
                              s.controller.positioning.scheme != vf::FineScheme::Free;
    if (end == RouteEnd::Stop && stops_itself) person.push_through = true;
    human = std::make_unique<HumanOperator>(person, learned_gain(s.controller), std::move(route), end,
                                            dt * static_cast<double>(operator_stride),
                                            derive_seed(s.seed, "subject", sub),
                                            derive_seed(s.seed, "trial", sub, tri));
  }
  const AutonomousDriver driver(s.op.autonomous_force_N);
  if (s.op.kind == OperatorSpec::Kind::Autonomous && !s.robot.planar)
    path_driver = std::make_unique<PathDriver>(s.op.autonomous_force_N,
                                               operator_route(s, path, guided, &end, &leave_s, &rejoin_s));
  if (s.task.kind == TaskSpec::Kind::Avoid) m.obstacle_intrusion_m = 0;  // the deepest, from outside

  const auto tare_ticks = static_cast<std::int64_t>(std::llround(s.tare_s / dt));
  const auto max_ticks = tare_ticks + static_cast<std::int64_t>(std::llround(s.duration_s / dt));
  const bool truth_is_target = s.task.kind == TaskSpec::Kind::Position;
  const double tube_half_m = 0.5 * s.path.width_m;

  ImageMeasurement latest;
  bool have_latest = false;
  Vec3d sensed = Vec3d::Zero();  // the controller's last x_a (the tracker places its offsets with it)
  std::size_t hint = path.empty() ? 0 : path.closest3(start).segment;
  std::size_t guided_hint = guided.empty() ? 0 : guided.closest3(start).segment;
  Sha256 hash;

  // Accumulators over the task phase (bounded: a run may be long).
  VisionErrorLog vision_err_px;
  ReversalFreeMean reversal_free(dt);
  double vision_sum = 0, vision_max = 0;
  std::int64_t seen_ticks = 0;  // task ticks with a measurement of the path
  double true_sum = 0, true_max = 0;
  std::int64_t task_ticks = 0;
  std::array<int, 2> last_dir{0, 0};
  double off_first = -1, off_last = -1;
  std::uint32_t prev_faults = 0;
  bool done = false;
  Vec3d f_hand = Vec3d::Zero();

  for (std::int64_t k = 0; k < max_ticks && !done; ++k) {
    const double t = static_cast<double>(k) * dt;
    if (interrupted()) {
      m.failure = "interrupted at t = " + std::to_string(t) + " s";
      break;
    }
    const bool taring = k < tare_ticks;
    const double t_task = t - s.tare_s;
    const Vec3d tip = robot.tool_tip_m();

    // Camera: frames captured now arrive after the latency.
    ControllerInput in;
    in.t_s = t;
    ImageMeasurement arrived;
    const std::uint32_t captured_before = camera.frames_captured();
    // The camera model sees the task plane only: a non-planar run has no view.
    const bool delivered = s.robot.planar && camera.update(t, tip, guided, s.path.width_m, &arrived);
    if (image) image->after_update(camera, captured_before, tip, guided, delivered, &arrived);
    if (delivered) {
      in.new_measurement = true;
      in.measurement = arrived;
      latest = arrived;
      have_latest = arrived.path_visible;
    }
    if (tracker && (delivered || camera.frames_captured() != captured_before)) {
      // vftrack's camera, with the same seed, sees the same tip at the same
      // times; on the other ticks neither camera changes.
      try {
        in.link_bytes = &tracker->exchange(static_cast<std::uint32_t>(k), t, tip, sensed);
      } catch (const std::runtime_error& e) {
        m.failure = e.what();
        break;
      }
      if (in.link_bytes->empty() == (delivered && arrived.path_visible)) {
        m.failure = "--tracker process: vftrack and the world's camera disagree at t = " + std::to_string(t) + " s";
        break;
      }
      in.new_measurement = false;  // the firmware gets vftrack's bytes instead
    }

    // The operator's push (none while taring).
    if (taring) {
      f_hand.setZero();
    } else if (human) {
      if ((k - tare_ticks) % operator_stride == 0) f_hand = human->force(t_task, tip);
    } else if (path_driver) {
      f_hand = path_driver->force(tip);
    } else {
      f_hand = driver.force(camera.direction_from_image(latest.tangent), have_latest);
    }

    // Sensors, controller, plant.
    const ForceSample fs = sensor.sample(f_hand, dt);
    in.counts = robot.encoder_counts();
    in.force_codes = fs.codes;
    in.force_saturated = fs.saturated;
    in.taring = taring;
    const ControllerState* st_ptr = nullptr;
    try {
      st_ptr = &controller.step(in, dt);
    } catch (const std::runtime_error& e) {
      if (!opt.keep_partial_on_error) throw;
      m.failure = std::string("the controller stopped at t = ") + std::to_string(t) + " s: " + e.what();
      break;
    }
    const ControllerState& st = *st_ptr;
    sensed = st.x_a;
    if (human) human->set_fixture_finishing(st.task_segment > 0);
    if (path_driver) path_driver->set_finishing(st.task_segment > 0 || st.fine_engaged);
    vf::board::sim::Actuation actuation;
    for (std::size_t i = 0; i < 3; ++i) actuation.duty[i] = st.duty[i];
    actuation.enabled = true;  // st.duty is 0 on an axis whose bridge is off
    actuation.brake = controller.brake();
    const double hand_n[3] = {f_hand.x(), f_hand.y(), f_hand.z()};
    robot.step(actuation, hand_n, dt);

    // Ground truth and metrics.
    const Vec3d tip_after = robot.tool_tip_m();
    // Where the task is judged: in the task plane for a planar task (the
    // servo holds z there), in space otherwise.
    const Vec3d judged = s.robot.planar ? Vec3d(tip_after.x(), tip_after.y(), 0.0) : tip_after;
    CurvePoint cp;
    if (!path.empty()) {
      cp = path.closest3_near(judged, hint);
      hint = cp.segment;
    }
    // The tube is about the guided path: exits are counted from it.
    CurvePoint cp_guided = cp;
    if (rounded) {
      cp_guided = guided.closest3_near(judged, guided_hint);
      guided_hint = cp_guided.segment;
    }
    const double true_err = truth_is_target ? (judged - s.task.target_m).norm() : cp.distance_m;
    if (!taring) {
      const std::int64_t task_tick = task_ticks++;
      // A tick with no measurement yet counts as 0 px in the means; with no
      // measurement in the whole task they have no data (NaN).
      const double ve = have_latest ? latest.point_px.norm() : 0.0;
      const float ve_sample = have_latest ? static_cast<float>(ve) : std::nanf("");
      if (!vision_err_px.push(ve_sample)) {
        m.failure = "cannot write the temporary file of the vision errors";
        break;
      }
      if (have_latest) {
        ++seen_ticks;
        vision_sum += static_cast<double>(ve_sample);
      }
      vision_max = std::max(vision_max, ve);
      true_sum += true_err;
      true_max = std::max(true_max, true_err);
      const bool tube_fixture = s.controller.fixture == FixtureChoice::Tube ||
                                (s.controller.fixture == FixtureChoice::TubeThenCone && st.task_segment == 0);
      if (tube_fixture && tube_half_m > 0 && cp_guided.distance_m > tube_half_m + 1e-6) ++m.exits;
      if (hard_cone) {
        const Vec3d to_target = s.controller.target - judged;
        const double along = to_target.dot(cone_axis);
        const double perp = (to_target - along * cone_axis).norm();
        // The tip region (inside S, where fine positioning takes over) is not the cone's.
        const bool in_tip = to_target.norm() <= std::max(s.controller.positioning.sphere_radius_m,
                                                        cone_epsilon_m / std::sin(std::atan(cone_tan)));
        if (!in_tip && perp > cone_tan * std::fabs(along) + 1e-6) ++m.exits;
      }
      if (st.fine_engaged && switch_time < 0) switch_time = t_task;
      if (st.stalled && stalled_at < 0) stalled_at = t_task;
      for (int i = 0; i < 2; ++i) {
        const double v = robot.axis(static_cast<std::size_t>(i)).velocity_m_per_s();
        const int dir = v > kReversalSpeed_m_per_s ? 1 : (v < -kReversalSpeed_m_per_s ? -1 : 0);
        if (dir != 0) {
          if (last_dir[static_cast<std::size_t>(i)] != 0 && dir != last_dir[static_cast<std::size_t>(i)])
            reversal_free.add_reversal(t_task);
          last_dir[static_cast<std::size_t>(i)] = dir;
        }
      }
      reversal_free.add_tick(task_tick, ve_sample);
      if (s.task.kind == TaskSpec::Kind::Avoid) {
        const double to_center = (tip_after.head<2>() - s.task.obstacle.center).norm();
        m.obstacle_intrusion_m = std::max(m.obstacle_intrusion_m, s.task.obstacle.radius_m - to_center);
        const bool near_obstacle = to_center < s.task.obstacle.radius_m + 10 * s.task.leave_threshold_m + 5e-3;
        if (near_obstacle && cp.distance_m > s.task.leave_threshold_m) {
          if (off_first < 0) off_first = t_task;
          off_last = t_task;
        }
      }
      const std::uint32_t new_faults = st.faults & ~prev_faults;
      if (new_faults != 0) ++m.faults;
      m.fault_bits |= st.faults;
      prev_faults = st.faults;

      // Completion.
      if (s.task.kind == TaskSpec::Kind::Position) {
        if (st.target_reached) {
          m.reached_target = true;
          done = true;
        }
      } else if (!path.empty() && cp.s_m >= path.length_m() - s.task.finish_tolerance_m) {
        done = true;
      }
      m.time_s = t_task + dt;
    }

    if (opt.record_trace || opt.hash_trace) {
      TraceRow row{t, tip_after.x(), tip_after.y(), st.x_a.x(), st.x_a.y(), f_hand.x(), f_hand.y(), st.f.x(),
                   st.f.y(), st.v_cmd.x(), st.v_cmd.y(), robot.velocity_m_per_s().x(), robot.velocity_m_per_s().y(),
                   st.duty[0], st.duty[1], have_latest ? latest.point_px.norm() : 0.0, true_err, cp.point.x(),
                   cp.point.y(), latest.half_width_px, st.c_tau_eff, static_cast<int>(st.mode), st.faults,
                   taring ? 0 : 1};
      if (opt.hash_trace) {
        const double nums[] = {row.t_s, row.tip_x_m, row.tip_y_m, row.enc_x_m, row.enc_y_m, row.f_hand_x_N,
                               row.f_hand_y_N, row.f_meas_x_N, row.f_meas_y_N, row.v_cmd_x_m_s, row.v_cmd_y_m_s,
                               row.duty_x, row.duty_y, row.vision_error_px, row.true_error_m};
        hash.update(nums, sizeof(nums));
      }
      if (opt.record_trace && opt.trace_out != nullptr) {
        write_trace_row(*opt.trace_out, opt.trace_condition, subject, trial, row);
        if (!*opt.trace_out) {
          m.failure = "cannot write the trace (disk full?)";
          break;
        }
      } else if (opt.record_trace) {
        result.trace.push_back(row);
      }
    }
    if (!std::isfinite(tip_after.x()) || !std::isfinite(tip_after.y())) {
      m.failure = "the simulation diverged (non-finite tool position)";
      break;
    }
  }

  m.completed = done;
  m.ticks = task_ticks;
  m.frames = camera.frames_captured();
  m.frames_dropped = camera.frames_dropped();
  if (!done && m.failure.empty()) {
    std::ostringstream msg;
    msg << "time limit of " << s.duration_s << " s reached before the task was done";
    if (stalled_at >= 0)
      msg << "; the runtime reported a stall (no progress for " << s.controller.stall_time_s << " s) at t = "
          << stalled_at << " s";
    m.failure = msg.str();
  }
  // A metric with no samples is NaN (null in summary.json, "n/a" printed).
  const double no_data = std::nan("");
  m.mean_error_px = m.max_error_px = m.mean_error_m = m.mean_error_px_no_reversals = no_data;
  m.late_mean_error_px = m.true_mean_error_m = m.true_max_error_m = m.true_mean_error_px = no_data;
  const double reversal_free_mean = reversal_free.finish();
  if (seen_ticks > 0) {
    m.mean_error_px = vision_sum / static_cast<double>(task_ticks);
    m.max_error_px = vision_max;
    const std::int64_t half = vision_err_px.size() / 2;
    double late = 0;
    std::int64_t late_seen = 0;
    const bool read = vision_err_px.visit_from(half, [&](float e) {
      if (std::isnan(e)) return;
      late += static_cast<double>(e);
      ++late_seen;
    });
    if (!read && m.failure.empty()) m.failure = "cannot read the temporary file of the vision errors";
    if (late_seen > 0) m.late_mean_error_px = late / static_cast<double>(vision_err_px.size() - half);
    m.mean_error_px_no_reversals = std::isnan(reversal_free_mean) ? m.mean_error_px : reversal_free_mean;
    m.mean_error_m = m.mean_error_px * s.camera.pixel_footprint_m;
  }
  if (task_ticks > 0) {
    m.true_mean_error_m = true_sum / static_cast<double>(task_ticks);
    m.true_max_error_m = true_max;
    m.true_mean_error_px = m.true_mean_error_m / s.camera.pixel_footprint_m;
  }
  if (s.task.kind == TaskSpec::Kind::Avoid) {
    m.avoidance_time_s = off_first >= 0 ? off_last - off_first : 0.0;
    m.path_time_s = m.time_s - m.avoidance_time_s;
  }
  m.time_after_switch_s = switch_time >= 0 && m.reached_target ? m.time_s - switch_time : std::nan("");
  if (opt.hash_trace) m.trace_sha256 = hash.hex();
  m.telemetry_sha256 = controller.telemetry_sha256();
  (void)leave_s;
  (void)rejoin_s;
  return result;
}

std::string condition_label(double value) {
  std::ostringstream o;
  o << value;
  return o.str();
}

StudyResult run_study(const Scenario& s, const RunOptions& opt, int threads,
                      const std::function<void(int, int)>& progress) {
  StudyResult out;
  const std::vector<double> values = s.study.sweep_key.empty() ? std::vector<double>{0.0} : s.study.sweep_values;
  struct Job {
    std::size_t condition;
    int subject, trial;
  };
  std::vector<Job> jobs;
  for (std::size_t c = 0; c < values.size(); ++c) {
    ConditionResult cr;
    cr.value = values[c];
    cr.label = s.study.sweep_key.empty() ? "" : condition_label(values[c]);
    out.conditions.push_back(cr);
    for (int subj = 0; subj < s.study.subjects; ++subj)
      for (int tr = 0; tr < s.study.trials; ++tr) jobs.push_back({c, subj, tr});
  }
  if (!opt.trace_csv.empty()) {
    const std::string problem = trace_size_problem(s);
    if (!problem.empty()) throw ConfigError(problem);
  }
  TraceParts parts{opt.trace_csv, opt.trace_csv.empty() ? 0 : jobs.size()};
  std::vector<RunResult> results(jobs.size());
  std::atomic<std::size_t> next{0};
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  const auto t0 = std::chrono::steady_clock::now();
  // The first error of any run ends the study and is rethrown here, not
  // from a worker thread (where it would end vfsim with std::terminate).
  std::exception_ptr error;
  std::mutex error_mutex;
  auto run_jobs = [&]() {
    for (std::size_t j = next++; j < jobs.size(); j = next++) {
      Scenario sc = s;
      if (!s.study.sweep_key.empty())
        apply_sweep(sc, s.study.sweep_key, values[jobs[j].condition], s.file + ": [study]");
      RunOptions o = opt;
      if (s.output.trace == OutputSpec::Trace::None) o.record_trace = false;
      if (s.output.trace == OutputSpec::Trace::First && (jobs[j].subject != 0 || jobs[j].trial != 0))
        o.record_trace = false;
      std::ofstream part;
      if (o.record_trace && !opt.trace_csv.empty()) {
        part.open(trace_part_path(opt.trace_csv, j), std::ios::binary);
        part << std::setprecision(kTraceDigits);
        o.trace_out = &part;
        o.trace_condition = out.conditions[jobs[j].condition].label;
      }
      // Same seed for every condition: each simulated subject meets every
      // condition with the same traits and the same noise draws.
      results[j] = run_once(sc, jobs[j].subject, jobs[j].trial, o);
      results[j].sweep_value = values[jobs[j].condition];
      const int d = ++done;
      if (progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        progress(d, static_cast<int>(jobs.size()));
      }
    }
  };
  auto worker = [&]() {
    try {
      run_jobs();
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      next = jobs.size();  // the other workers stop after their run
    }
  };
  const int n_threads = std::max(1, std::min<int>(threads, static_cast<int>(jobs.size())));
  if (n_threads == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int i = 0; i < n_threads; ++i) pool.emplace_back(worker);
    for (auto& th : pool) th.join();
  }
  if (error) std::rethrow_exception(error);
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!opt.trace_csv.empty()) parts.join();

  for (std::size_t j = 0; j < jobs.size(); ++j) {
    out.simulated_s += results[j].metrics.time_s + s.tare_s;
    out.conditions[jobs[j].condition].runs.push_back(std::move(results[j]));
  }
  const std::vector<std::string> metrics = known_metrics();
  for (ConditionResult& cr : out.conditions) {
    for (const std::string& name : metrics) {
      std::vector<double> all;
      std::vector<double> per_subject;
      for (int subj = 0; subj < s.study.subjects; ++subj) {
        std::vector<double> trials;
        // A metric a run does not have (NaN, e.g. the time after a switch
        // that never came) is left out of the means; `completed` counts runs.
        for (const RunResult& r : cr.runs)
          if (r.subject == subj && std::isfinite(r.metrics.metric(name))) trials.push_back(r.metrics.metric(name));
        all.insert(all.end(), trials.begin(), trials.end());
        if (!trials.empty()) per_subject.push_back(mean(trials));
      }
      cr.mean[name] = all.empty() ? std::nan("") : mean(all);
      cr.subject_sd[name] = sample_sd(per_subject);
      cr.subject_means[name] = per_subject;
    }
  }
  out.ttests = study_ttests(s, out.conditions);  // Tables II and IV
  return out;
}

}  // namespace vfsim::world
