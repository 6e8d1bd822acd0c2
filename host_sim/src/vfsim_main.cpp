// vfsim: the host front end of vfcore. Each subcommand is one job:
//   law    apply a fixture to a recorded stream of positions and forces
//   field  draw what a fixture does on a slice through it
//   run    one scenario in the simulated world (trace, summary, plots)
//   hil    the same, with the firmware over serial links (QEMU, a process, a board)
//   paper  every experiment of the paper, side by side with its tables
//   calibrate  fit the simulated user to the paper's user studies
#include "field_command.hpp"
#include "law_command.hpp"
#include "vfsim/world/calibration.hpp"
#include "vfsim/world/cameras_command.hpp"
#include "vfsim/world/commands.hpp"
#include "vfsim/world/stress.hpp"
#include "vfsim/world/tracker_process.hpp"
#include "vfsim/world/hil.hpp"

#include <vf/cli_parse.hpp>

#include <algorithm>
#include <fstream>
#include <iostream>

namespace {

int run(int argc, char** argv) {
  CLI::App app{"vfsim: run vfcore's virtual-fixture controller on the host"};
  app.require_subcommand(1);
  vf::cli::conventions(app);

  std::string fixture_path;
  std::string in_path = "-";
  std::string out_path = "-";
  CLI::App* law = app.add_subcommand(
      "law", "Apply FIXTURE.toml to ticks read as CSV (x,y,z,fx,fy,fz; m, N); writes v_cmd_x_m_s,v_cmd_y_m_s,v_cmd_z_m_s,... (docs/fixture-format.md)");
  law->add_option("fixture", fixture_path, "Fixture file (TOML, SI units)")->required();
  law->add_option("--in", in_path, "Input CSV (default: standard input)");
  law->add_option("--out", out_path, "Output CSV (default: standard output)");

  std::string field_fixture;
  std::string field_out;
  vfsim::FieldOptions field_options;
  std::vector<double> field_box;
  std::vector<double> field_push;
  CLI::App* field = app.add_subcommand(
      "field", "Picture of FIXTURE.toml on the slice z = const: arrows for one push, admittance rings");
  field->add_option("fixture", field_fixture, "Fixture file (TOML, SI units)")->required();
  field->add_option("--out", field_out, "Picture (.png, .svg, .pdf) or, ending in .csv, the data only")->required();
  field->add_option("--grid", field_options.grid, "Grid points per side (default 41)");
  field->add_option("--z", field_options.z_m, "The slice, m (default 0)")->check(vf::cli::finite_real());
  field->add_option("--box", field_box, "x_min x_max y_min y_max, m (default: the geometry)")
      ->expected(4)
      ->check(vf::cli::finite_real());
  field->add_option("--push", field_push, "fx fy fz, N (default 1 N along +x, or toward the target)")
      ->expected(3)
      ->check(vf::cli::finite_real());
  field->add_option("--python", field_options.python, "Python with matplotlib (default /usr/bin/python3)");

  std::string run_scenario;
  std::string run_out;
  vfsim::world::RunCommandOptions run_options;
  bool run_no_plots = false;
  CLI::App* run = app.add_subcommand(
      "run", "Run SCENARIO.toml in the simulated world: DIR/trace.csv, DIR/summary.json, plots");
  run->add_option("scenario", run_scenario, "Scenario file (TOML, docs/scenario-format.md)")->required();
  run->add_option("--out", run_out, "Output directory")->required();
  run->add_option("--threads", run_options.threads, "Worker threads for studies (default: one per core)");
  run->add_flag("--no-plots", run_no_plots, "Skip the PNG plots");
  std::string run_tracker = "inline";
  std::string run_vftrack;
  run->add_option("--tracker", run_tracker,
                  "inline (in-process) or process (vftrack as a separate process over a pty, docs/vftrack.md)")
      ->check(CLI::IsMember({"inline", "process"}))
      ->capture_default_str();
  run->add_option("--vftrack", run_vftrack, "--tracker process: the vftrack executable (default: the one next to vfsim)");

  std::string paper_out;
  vfsim::world::PaperCommandOptions paper_options;
  bool paper_no_plots = false;
  CLI::App* paper = app.add_subcommand(
      "paper", "Run every experiment of the paper; print the side-by-side tables, write DIR/report.md");
  paper->add_option("--out", paper_out, "Output directory")->required();
  paper->add_option("--scenarios", paper_options.scenario_dir, "Scenario directory (default: host_sim/scenarios)");
  paper->add_option("--threads", paper_options.threads, "Worker threads (default: one per core)");
  paper->add_flag("--no-plots", paper_no_plots, "Skip the PNG plots");

  std::string compare_out;
  vfsim::world::CompareCommandOptions compare_options;
  CLI::App* compare = app.add_subcommand(
      "compare", "The paper's vision scheme vs latency compensation + curvature feed-forward: ratios new/paper");
  compare->add_option("--out", compare_out, "Output directory (DIR/compare.md)")->required();
  compare->add_option("--scenarios", compare_options.scenario_dir, "Scenario directory (default: host_sim/scenarios)");
  compare->add_option("--threads", compare_options.threads, "Worker threads (default: one per core)");

  std::string cameras_out;
  vfsim::world::CamerasCommandOptions cameras_options;
  CLI::App* cameras = app.add_subcommand(
      "cameras", "The robot-only baselines with camera = model and camera = image, beside the paper (docs/vftrack.md)");
  cameras->add_option("--out", cameras_out, "Output directory (DIR/cameras.md)")->required();
  cameras->add_option("--scenarios", cameras_options.scenario_dir, "Scenario directory (default: host_sim/scenarios)");
  cameras->add_option("--threads", cameras_options.threads, "Worker threads (default: one per core)");

  std::string hil_scenario;
  std::string hil_out;
  std::string hil_mode = "lock-step";
  vfsim::world::HilOptions hil_options;
  bool hil_no_plots = false;
  CLI::App* hil = app.add_subcommand(
      "hil", "Run SCENARIO.toml with the firmware over serial links (docs/hil.md): the same outputs as run");
  hil->add_option("scenario", hil_scenario, "Scenario file (TOML, docs/scenario-format.md)")->required();
  hil->add_option("--target", hil_options.target, "qemu, host-process, or the tty of a board's HIL link")
      ->capture_default_str();
  hil->add_option("--out", hil_out, "Output directory")->required();
  hil->add_option("--firmware", hil_options.firmware,
                  "QEMU: the HIL ELF; host-process: vf_firmware_host (default: this build's)");
  hil->add_option("--host-link", hil_options.host_link_tty, "a board: the tty of its host link");
  hil->add_option("--baud", hil_options.baud, "a board: the ttys' baud rate")->capture_default_str();
  hil->add_option("--mode", hil_mode, "lock-step (deterministic) or free-running (the firmware's own clock)")
      ->check(CLI::IsMember({"lock-step", "free-running"}))
      ->capture_default_str();
  hil->add_option("--timeout", hil_options.timeout_s, "longest wait for the firmware, s")
      ->check(vf::cli::real_in(0.001, 86400.0, "s"))
      ->capture_default_str();
  std::string hil_tracker = "inline";
  std::string hil_vftrack;
  hil->add_option("--tracker", hil_tracker,
                  "inline, or process: vftrack feeds the measurements on the host link, over a pty")
      ->check(CLI::IsMember({"inline", "process"}))
      ->capture_default_str();
  hil->add_option("--vftrack", hil_vftrack, "--tracker process: the vftrack executable (default: the one next to vfsim)");
  hil->add_option("--inject-corrupt-sensing", hil_options.corrupt_sensing_tick,
                  "fault injection: flip a byte of this tick's HilSensing frame (its CRC fails)");
  hil->add_flag("--no-plots", hil_no_plots, "Skip the PNG plots");

  vfsim::world::CalibrateOptions calibrate_options;
  CLI::App* calibrate = app.add_subcommand(
      "calibrate", "Fit the simulated user to the paper's user studies (Tables I, III, V; docs/world-models.md)");
  calibrate->add_option("--scenarios", calibrate_options.scenario_dir, "Scenario directory (default: host_sim/scenarios)");
  calibrate->add_option("--subjects", calibrate_options.subjects, "Subjects per study during the fit")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  calibrate->add_option("--trials", calibrate_options.trials, "Trials per subject and condition during the fit")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  calibrate->add_option("--rounds", calibrate_options.rounds, "Coordinate-search rounds")
      ->check(CLI::Range(0, 20))
      ->capture_default_str();
  calibrate->add_option("--threads", calibrate_options.threads, "Worker threads (default: one per core)");
  calibrate->add_flag("--write", calibrate_options.write, "Freeze the fitted values into the scenarios' [operator] tables");

  std::string stress_out;
  vfsim::world::StressCommandOptions stress_options;
  CLI::App* stress = app.add_subcommand("stress", "Random tasks in the closed loop against the invariants (docs/stress.md)");
  stress->add_option("--count", stress_options.count, "Tasks of the planar families")->check(CLI::Range(1, 1000000))->capture_default_str();
  stress->add_option("--helix-count", stress_options.helix_count, "Tasks of the helix family (3-D; default: count / 5)")
      ->check(CLI::Range(0, 1000000));
  stress->add_option("--seed", stress_options.seed, "Seed of the draws")->capture_default_str();
  stress->add_option("--out", stress_out, "Output directory (failures.md, stress.json, failures/*.toml)")->required();
  stress->add_option("--threads", stress_options.threads, "Worker threads (default: one per core)");
  stress->add_option("--max-failures", stress_options.max_failures,
                     "Exit 0 while at most this many tasks fail (a regression gate for known failures)")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();

  VF_CLI_PARSE(app, argc, argv)

  if (calibrate->parsed()) return vfsim::world::calibrate_command(calibrate_options, std::cout, std::cerr);
  if (stress->parsed()) return vfsim::world::stress_command(stress_out, stress_options, std::cout, std::cerr);

  if (hil->parsed()) {
    hil_options.mode = hil_mode == "free-running" ? vf::protocol::HilMode::FreeRunning : vf::protocol::HilMode::LockStep;
    vfsim::world::RunCommandOptions o;
    o.plots = !hil_no_plots;
    o.hil = &hil_options;
    if (hil_tracker == "process") {
      o.vftrack = hil_vftrack.empty() ? vfsim::world::find_vftrack() : hil_vftrack;
      if (o.vftrack.empty()) {
        std::cerr << "vfsim hil: --tracker process: no vftrack next to vfsim; give --vftrack PATH\n";
        return 2;
      }
    }
    return vfsim::world::run_command(hil_scenario, hil_out, o, std::cout, std::cerr);
  }

  if (cameras->parsed()) return vfsim::world::cameras_command(cameras_out, cameras_options, std::cout, std::cerr);
  if (compare->parsed()) return vfsim::world::compare_command(compare_out, compare_options, std::cout, std::cerr);

  if (run->parsed()) {
    run_options.plots = !run_no_plots;
    if (run_tracker == "process") {
      run_options.vftrack = run_vftrack.empty() ? vfsim::world::find_vftrack() : run_vftrack;
      if (run_options.vftrack.empty()) {
        std::cerr << "vfsim run: --tracker process: no vftrack next to vfsim; give --vftrack PATH\n";
        return 2;
      }
    }
    return vfsim::world::run_command(run_scenario, run_out, run_options, std::cout, std::cerr);
  }
  if (paper->parsed()) {
    paper_options.plots = !paper_no_plots;
    return vfsim::world::paper_command(paper_out, paper_options, std::cout, std::cerr);
  }

  if (field->parsed()) {
    if (field_box.size() == 4) {
      field_options.have_box = true;
      std::copy(field_box.begin(), field_box.end(), field_options.box.begin());
    }
    if (field_push.size() == 3) {
      field_options.have_push = true;
      std::copy(field_push.begin(), field_push.end(), field_options.push.begin());
    }
    return vfsim::run_field(field_fixture, field_out, field_options, std::cerr);
  }

  if (law->parsed()) {
    std::ifstream in_file;
    std::istream* in = &std::cin;
    if (in_path != "-") {
      in_file.open(in_path);
      if (!in_file) {
        std::cerr << "vfsim law: cannot open input " << in_path << "\n";
        return 2;
      }
      in = &in_file;
    }
    std::ofstream out_file;
    std::ostream* out = &std::cout;
    if (out_path != "-") {
      out_file.open(out_path);
      if (!out_file) {
        std::cerr << "vfsim law: cannot open output " << out_path << "\n";
        return 2;
      }
      out = &out_file;
    }
    return vfsim::run_law(fixture_path, *in, in_path == "-" ? "stdin" : in_path, *out, std::cerr);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return vf::cli::run_reporting_errors("vfsim", [&] { return run(argc, argv); });
}
