#pragma once
// One control tick of the fixture math: state in, command out.
//   FixtureOutput out = fixture.step({x_a, f});
// applies the fixture's guidance, the admittance law (6) and the velocity
// scaling (31)-(32); near a target, the fine-positioning schemes of II-B2.
#include "vf/fixture_types.hpp"
#include "vf/curvature_speed.hpp"
#include "vf/parameters.hpp"
#include "vf/task.hpp"

namespace vf {

struct FixtureConfig {
  FixtureKind kind = FixtureKind::None;
  Admittance admittance;
  Scaling scaling;
  Vec3 target = Vec3::Zero();  // x_t, m (Target, Cone)
  Real k_d = 0;                // 1/m (Curve, Plane, Tube, Cone)
  // Plane, tube, cone, positioning and task; their defaults leave None,
  // Target and Curve unaffected.
  PlaneConfig plane;
  TubeConfig tube;              // radius, epsilon, n; c_tau outside is admittance.c_tau
  ConeConfig cone;              // start, alpha, epsilon, n; target above
  PositioningConfig positioning;  // Target and Cone: S(rho), schemes, slow-down, tolerance
  TaskConfig task;              // Task: the segments (admittance.c_tau is unused)
  Real control_period_s = 0.01F;  // T, for eq. (18); the paper's 100 Hz
  // Curve and tube (alone or as task segments): the speed cap for the path's
  // curvature near s_hat (vf/curvature_speed.hpp); a_lat = 0 leaves it off.
  CurvatureSpeedConfig curvature_speed;
};

// What is wrong with a configuration: `field` is the offending key's row of
// the parameter table (vf/parameters.hpp), `key` its name as in
// docs/fixture-format.md (e.g. "radius"), `segment` is the task segment
// index or -1, and `problem` says what is wrong. key == nullptr: no problem.
struct ConfigProblem {
  const char* key = nullptr;
  const char* problem = nullptr;
  int segment = -1;
  ParamKey field = ParamKey::Kind;
  bool out_of_range = false;  // outside the table's range (else: conflicts with another key)
  bool ok() const { return key == nullptr; }
};

// Every key of every kind: the table's ranges, then what relates keys.
ConfigProblem check_fixture_config(const FixtureConfig& config);
// Parts of it, for a configuration that arrives in parts (TaskUpload): the
// keys one segment holds by itself (reported with `index` as its segment),
// and the task-wide ones (c, the scaling, the control period, blend_samples).
ConfigProblem check_segment(const TaskSegment& segment, int index, const Scaling& scaling);
ConfigProblem check_shared_fields(const FixtureConfig& config);

// A single fixture (Target, Curve, Plane, Tube, Cone) as the one segment it is.
TaskSegment single_segment(const FixtureConfig& config);

// A fixture and its state (the closest-point tracker, the fine-positioning
// scheme, the task). The path and tracker are owned by the caller; the fixture
// holds no heap and no globals. A configuration that check_fixture_config
// rejects gives v = 0 and Mode::Invalid on every tick.
class VirtualFixture {
 public:
  VirtualFixture(const FixtureConfig& config, const Path* path, ClosestPointTracker* tracker);

  FixtureOutput step(const FixtureInput& in);
  // The same, written into `out` in place (every field): the tick's copy of
  // the output is then the only one.
  void step(const FixtureInput& in, FixtureOutput& out);

  const FixtureConfig& config() const { return config_; }
  const ConfigProblem& problem() const { return problem_; }
  // Parameters take effect on the next tick; the law is memoryless in them,
  // so the change is bumpless up to the change of the law itself.
  void set_admittance(const Admittance& a) { config_.admittance = a; }
  void set_scaling(const Scaling& s) { config_.scaling = s; }
  // Back to the start: positioning disengaged, task at segment 0, tracker
  // searching afresh.
  void reset();
  // Back to the start as reset() is, in place, with the tracker keeping what
  // it knows; with a new k_d (which the segments take at configuration).
  void restart() { configure(); }
  void restart(Real k_d) {
    config_.k_d = k_d;
    configure();
  }
  const TaskRunner& task() const { return task_; }
  // The task segments' storage, for an upload that writes the next task's
  // segments in place (vf::runtime::TaskLoader), so that a task is kept
  // once. The fixture does not run between the upload's begin and commit,
  // and the commit installs a whole new configuration.
  TaskConfig& task_storage() { return config_.task; }

 private:
  void configure();
  // p(s_hat) and delta_p: the input's reference, or the path tracker's.
  ClosestPoint closest_point(const FixtureInput& in);

  FixtureConfig config_;
  const Path* path_;
  ClosestPointTracker* tracker_;
  ConfigProblem problem_;
  TaskSegment single_;     // Plane, Tube, Cone, positioning Target as one segment
  SegmentRunner runner_;
  TaskRunner task_;
  Vec3 v_previous_ = Vec3::Zero();
};

}  // namespace vf
