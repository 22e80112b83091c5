// The summary's formats: plain C++, no deal.II (cheap TU).
#include <continuum/flow_summary.h>

#include <iomanip>
#include <sstream>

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
        << "  \"material\": " << quoted(material) << ",\n"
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
        << n_cells << " cells, " << n_ranks << " rank(s)\n";
    if (!material.empty())
      out << "  material (from the table): " << material << "\n";
    out << "  converged " << (converged ? "yes" : "NO") << ", flowing "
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

  std::string
  inherited_material(const coupling::Rheology &law)
  {
    if (const auto m = law.material())
      return coupling::describe(*m);
    return law.measured() ? "not recorded in the table" : "";
  }
} // namespace cohflow::continuum
