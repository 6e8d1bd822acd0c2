// vfsim: the host front end of vfcore. Each subcommand is one job:
//   law    apply a fixture to a recorded stream of positions and forces
#include "law_command.hpp"

#include <CLI/CLI.hpp>

#include <fstream>
#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"vfsim: run vfcore's virtual-fixture controller on the host"};
  app.require_subcommand(1);

  std::string fixture_path;
  std::string in_path = "-";
  std::string out_path = "-";
  CLI::App* law = app.add_subcommand(
      "law", "Apply FIXTURE.toml to ticks read as CSV (x,y,z,fx,fy,fz; m, N); writes vx,vy,vz,... (m/s)");
  law->add_option("fixture", fixture_path, "Fixture file (TOML, SI units)")->required();
  law->add_option("--in", in_path, "Input CSV (default: standard input)");
  law->add_option("--out", out_path, "Output CSV (default: standard output)");

  CLI11_PARSE(app, argc, argv);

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
