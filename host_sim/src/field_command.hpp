#pragma once
// `vfsim field FIXTURE.toml --out field.png`: what a fixture does on a slice
// z = const through it, like the paper's Figs. 1-4. At each point of a grid
// the fixture starts afresh and meets (a) one given push, drawn as an arrow,
// and (b) pushes of the same size in 16 directions of the slice, whose
// velocities outline the admittance there (a circle when isotropic, a
// segment when hard). vfsim writes the numbers; host_sim/plot_field.py
// (python3-matplotlib) draws them.
#include <array>
#include <iosfwd>
#include <string>

namespace vfsim {

struct FieldOptions {
  int grid = 41;                    // points per side
  double z_m = 0;                   // the slice
  bool have_box = false;
  std::array<double, 4> box{};      // x_min, x_max, y_min, y_max (m)
  bool have_push = false;
  std::array<double, 3> push{};     // N; default: 1 N along +x, or toward the target
  std::string python = "/usr/bin/python3";
  std::string script;               // default: host_sim/plot_field.py of the source tree
};

// When OUT ends in ".csv", writes the grid there and the geometry (path,
// targets, start) to OUT without ".csv" plus ".geom.csv". Otherwise writes both
// to a temporary directory, runs the script to render OUT, and removes them.
// Returns the exit code; errors go to `err`.
int run_field(const std::string& fixture_path, const std::string& out_path, const FieldOptions& options,
              std::ostream& err);

}  // namespace vfsim
