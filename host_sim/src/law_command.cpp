#include "law_command.hpp"

#include "csv.hpp"
#include "fixture_toml.hpp"

#include <ostream>
#include <sstream>

namespace vfsim {

int run_law(const std::string& fixture_path, std::istream& in, const std::string& in_name,
            std::ostream& out, std::ostream& err) {
  FixtureFile file;
  std::vector<std::vector<vf::Real>> rows;
  try {
    file = load_fixture_file(fixture_path);
    rows = read_numeric_csv(in, in_name, {"x", "y", "z", "fx", "fy", "fz"});
  } catch (const ConfigError& e) {
    err << "vfsim law: " << e.what() << "\n";
    return 2;
  } catch (const CsvError& e) {
    err << "vfsim law: " << e.what() << "\n";
    return 2;
  }

  FixtureSession session(file);
  // Render everything first: a run either writes all its rows or none.
  std::ostringstream text;
  // The names and units of trace.csv where the quantity is the same
  // (v_cmd_*_m_s, c_tau_eff, mode as a name); direction_* is a unit vector,
  // k_f the factor of eq. (31), clamped 0 or 1.
  text << "v_cmd_x_m_s,v_cmd_y_m_s,v_cmd_z_m_s,c_tau_eff,mode,error_m,error_x_m,error_y_m,error_z_m,"
          "direction_x_unit,direction_y_unit,direction_z_unit,k_f_ratio,clamped_flag,s_hat_m\n";
  for (const std::vector<vf::Real>& r : rows) {
    vf::FixtureInput input;
    input.x_a = vf::Vec3(r[0], r[1], r[2]);
    input.f = vf::Vec3(r[3], r[4], r[5]);
    const vf::FixtureOutput o = session.step(input);
    const vf::Real err_m = o.error.norm();
    text << format_real(o.v.x()) << ',' << format_real(o.v.y()) << ',' << format_real(o.v.z())
         << ',' << format_real(o.c_tau_eff) << ',' << vf::mode_name(o.mode) << ','
         << format_real(err_m) << ',' << format_real(o.error.x()) << ','
         << format_real(o.error.y()) << ',' << format_real(o.error.z()) << ','
         << format_real(o.direction.x()) << ',' << format_real(o.direction.y()) << ','
         << format_real(o.direction.z()) << ',' << format_real(o.k_f) << ','
         << (o.clamped ? 1 : 0) << ',' << format_real(o.s_hat_m) << '\n';
  }
  out << text.str();
  out.flush();
  if (!out) {
    err << "vfsim law: could not write the output\n";
    return 1;
  }
  return 0;
}

}  // namespace vfsim
