// The summary's formats and the profile files: plain C++, no deal.II
// (cheap TU).
#include <continuum/flow_summary.h>
#include <coupling/output_directory.h>

#include <algorithm>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "flow_files.h"

namespace cohflow::continuum
{
  namespace
  {
    std::string
    quoted(const std::string &s)
    {
      std::string out = "\"";
      for (char c : s)
        out +=
          (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
      return out + "\"";
    }
  } // namespace

  std::string
  FlowSummary::to_json() const
  {
    std::ostringstream out;
    out << std::setprecision(10);
    out << "{\n"
        << "  \"scene\": " << quoted(scene) << ",\n"
        << "  \"rheology\": " << quoted(rheology) << ",\n"
        << "  \"ranks\": " << n_ranks << ",\n"
        << "  \"cells\": " << n_cells << ",\n"
        << "  \"dofs\": " << n_dofs << ",\n"
        << "  \"converged\": " << (converged ? "true" : "false") << ",\n"
        << "  \"flowing\": " << (flowing ? "true" : "false") << ",\n"
        << "  \"diagnosis\": " << quoted(diagnosis) << ",\n"
        << "  \"regularization_epsilon\": " << epsilon << ",\n"
        << "  \"flux\": " << flux << ",\n"
        << "  \"surface_velocity\": " << surface_velocity << ",\n"
        << "  \"plug_thickness\": " << plug_thickness << ",\n"
        << "  \"reference\": " << quoted(reference) << ",\n"
        << "  \"reference_l2_error\": " << reference_l2_error << ",\n"
        << "  \"reference_surface_velocity\": " << reference_surface_velocity
        << ",\n"
        << "  \"reference_plug_thickness\": " << reference_plug_thickness
        << ",\n"
        << "  \"reference_flux\": " << reference_flux << ",\n"
        << "  \"picard_iterations\": " << picard_iterations << ",\n"
        << "  \"newton_iterations\": " << newton_iterations << ",\n"
        << "  \"newton_iterations_last_stage\": "
        << newton_iterations_last_stage << ",\n"
        << "  \"linear_solves\": " << linear_solves << ",\n"
        << "  \"linear_iterations\": " << linear_iterations << ",\n"
        << "  \"final_residual\": " << final_residual << ",\n"
        << "  \"roundoff_floor\": " << roundoff_floor << ",\n"
        << "  \"ic_clamped_points\": " << ic_clamped_points << ",\n"
        << "  \"nonlinear_solve_time\": " << nonlinear_solve_time << ",\n"
        << "  \"linear_solve_time\": " << linear_solve_time << ",\n"
        << "  \"continuation_stages\": " << continuation_stages << ",\n"
        << "  \"amg_setups\": " << amg_setups << ",\n"
        << "  \"truncated_linear_solves\": " << truncated_linear_solves << ",\n"
        << "  \"energy_steps\": " << energy_steps << ",\n"
        << "  \"energy_fallbacks\": " << energy_fallbacks << ",\n"
        << "  \"final_nonlinear_solve_time\": " << final_nonlinear_solve_time
        << ",\n"
        << "  \"one_linear_solve_time\": " << one_linear_solve_time << ",\n"
        << "  \"final_nonlinear_solve_cpu_time\": "
        << final_nonlinear_solve_cpu_time << ",\n"
        << "  \"one_linear_solve_cpu_time\": " << one_linear_solve_cpu_time
        << ",\n"
        << "  \"one_linear_solve_iterations\": " << one_linear_solve_iterations
        << ",\n"
        << "  \"wall_time\": " << wall_time << "\n"
        << "}\n";
    return out.str();
  }

  std::string
  FlowSummary::to_text() const
  {
    std::ostringstream out;
    out << std::setprecision(6);
    out << scene << " with " << rheology << ": " << n_dofs << " DoFs, "
        << n_cells << " cells, " << n_ranks << " rank(s)\n"
        << "  converged " << (converged ? "yes" : "NO") << ", flowing "
        << (flowing ? "yes" : "no") << ", |R|/|F| = " << final_residual << "\n"
        << "  Picard " << picard_iterations << ", Newton " << newton_iterations
        << " (last stage " << newton_iterations_last_stage << "), "
        << linear_solves << " linear solves, " << linear_iterations
        << " CG iterations\n"
        << "  flux " << flux << ", surface velocity " << surface_velocity
        << " m/s, plug thickness " << plug_thickness << " m\n";
    if (!reference.empty())
      out << "  reference (" << reference << "): relative L2 error "
          << reference_l2_error << ", surface velocity "
          << reference_surface_velocity << ", plug " << reference_plug_thickness
          << "\n";
    out << "  time: nonlinear solve " << nonlinear_solve_time
        << " s (linear solves " << linear_solve_time << " s), wall "
        << wall_time << " s\n";
    if (one_linear_solve_time > 0)
      out << "  final mesh: nonlinear solve " << final_nonlinear_solve_time
          << " s = " << final_nonlinear_solve_time / one_linear_solve_time
          << " x one linear solve (assembly + AMG + CG, "
          << one_linear_solve_time << " s; CPU time ratio "
          << final_nonlinear_solve_cpu_time / one_linear_solve_cpu_time << "); "
          << continuation_stages << " epsilon stage(s), " << amg_setups
          << " AMG setup(s)\n";
    if (!diagnosis.empty())
      out << "  note: " << diagnosis << "\n";
    if (coverage.tracked)
      {
        out << coverage.to_text();
        if (const auto note = coverage.message(); !note.empty())
          out << "note: " << note << "\n";
      }
    return out.str();
  }

  // profile.csv, profile.png (gnuplot, pngcairo), summary.json/.txt,
  // coverage.json (a law that tracks its queries).
  void
  write_profile_files(const std::filesystem::path &dir,
                      const FlowSummary           &summary,
                      const ProfileAxis           &axis)
  {
    std::ostringstream csv;
    csv << std::setprecision(12) << axis.name
        << ",u,u_reference,p,I,eta_eff,shear_rate,stress,yield_stress\n";
    for (const auto &pt : summary.profile)
      csv << pt.s << ',' << pt.u << ',' << pt.u_reference << ',' << pt.pressure
          << ',' << pt.I << ',' << pt.viscosity << ',' << pt.shear_rate << ','
          << pt.stress << ',' << pt.yield_stress << '\n';
    coupling::write_text_atomically(dir / "profile.csv", csv.str());
    // The same table whitespace-separated (numdiff, awk, gnuplot).
    std::string dat = "# " + csv.str();
    std::replace(dat.begin(), dat.end(), ',', ' ');
    coupling::write_text_atomically(dir / "profile.dat", dat);
    coupling::write_text_atomically(dir / "summary.json", summary.to_json());
    coupling::write_text_atomically(dir / "summary.txt", summary.to_text());
    if (summary.coverage.tracked)
      coupling::write_text_atomically(dir / "coverage.json",
                                      summary.coverage.to_json());

    std::ostringstream gp;
    gp << "set terminal pngcairo size 900,650 font 'sans,12'\n"
       << "set output 'profile.png.tmp'\n"
       << "set datafile separator ','\n"
       << "set grid\n"
       << (axis.vertical ? "set key left top\n" : "set key center center\n")
       << "set title '" << summary.scene << ", " << summary.rheology
       << "' noenhanced\n"; // file names carry underscores
    const std::string fe_cols  = axis.vertical ? "2:1" : "1:2";
    const std::string ref_cols = axis.vertical ? "3:1" : "1:3";
    const std::string s_label  = "'" + axis.name + " [m]'";
    gp << (axis.vertical ?
             "set xlabel 'u [m/s]'\nset ylabel " + s_label + "\n" :
             "set xlabel " + s_label + "\nset ylabel 'u [m/s]'\n")
       << "plot 'profile.csv' skip 1 using " << fe_cols
       << " with lines lw 3 lc rgb '#1f77b4' title 'finite elements'";
    if (!summary.reference.empty())
      gp << ", '' skip 1 using " << ref_cols
         << " with lines lw 2 dt 2 lc rgb '#d62728' title 'reference: "
         << summary.reference << "'";
    gp << "\n";
    coupling::write_text_atomically(dir / "profile.gp", gp.str());
    const std::string command = "cd '" + dir.string() +
                                "' && gnuplot profile.gp > /dev/null 2>&1 && "
                                "mv -f profile.png.tmp profile.png";
    if (std::system(command.c_str()) != 0)
      std::cerr << "cohflow: warning: gnuplot failed; no profile.png"
                << std::endl;
  }

} // namespace cohflow::continuum
