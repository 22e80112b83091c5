// The summary's formats: plain C++, no deal.II (cheap TU).
#include <continuum/flow_summary.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>
#include <utility>
#include <vector>

#include "reporting.h"

namespace cohflow::continuum
{
  namespace
  {
    std::string
    quoted(const std::string &s)
    {
      std::string out = "\"";
      for (char c : s)
        if (c == '"' || c == '\\')
          out += std::string("\\") + c;
        else if (static_cast<unsigned char>(c) < 0x20)
          {
            char escaped[8];
            std::snprintf(escaped, sizeof escaped, "\\u%04x", c);
            out += escaped;
          }
        else
          out += c;
      return out + "\"";
    }

    /// A number (10 digits), or null for none or a non-finite one (JSON
    /// has no NaN or infinity).
    std::string
    json_number(const std::optional<double> &x)
    {
      if (!x || !std::isfinite(*x))
        return "null";
      std::ostringstream out;
      out << std::setprecision(10) << *x;
      return out.str();
    }

    /// A JSON key from a quantity's name: "plug half-width" ->
    /// "plug_half_width".
    std::string
    key_of(const std::string &name)
    {
      std::string key;
      for (const char c : name)
        key += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
      return key;
    }
  } // namespace

  // Every number through json_number(): a non-finite one (a stopped
  // iteration's residual) or a missing one is null, so that the file stays
  // JSON.
  std::string
  FlowSummary::to_json() const
  {
    const auto flag  = [](bool b) { return std::string(b ? "true" : "false"); };
    const auto count = [](auto n) { return std::to_string(n); };
    std::vector<std::pair<std::string, std::string>> fields = {
      {"scene", quoted(scene)},
      {"rheology", quoted(rheology)},
      {"material", quoted(material)},
      {"ranks", count(n_ranks)},
      {"cells", count(n_cells)},
      {"dofs", count(n_dofs)},
      {"converged", flag(converged)},
      {"converged_at_roundoff_floor", flag(converged_at_roundoff_floor)},
      {"flowing", flag(flowing)},
      {"diagnosis", quoted(diagnosis)},
      {"regularization_epsilon", json_number(epsilon)},
      {"accuracy_target", json_number(accuracy)},
      {"flux", json_number(flux)},
      {"surface_velocity", json_number(surface_velocity)},
      {"surface_velocity_name", quoted(names.velocity)},
      {"plug_thickness", json_number(plug_thickness)},
      {"plug_thickness_name", quoted(names.plug)},
      {"plug_thickness_method", quoted(plug_method)},
      {"plug_thickness_from_solution",
       json_number(plug_thickness_from_solution)},
      {"reference", quoted(reference)},
      {"reference_l2_error", json_number(reference_l2_error)},
      {"reference_surface_velocity", json_number(reference_surface_velocity)},
      {"reference_plug_thickness", json_number(reference_plug_thickness)},
      {"reference_flux", json_number(reference_flux)},
      {"regularization_error", json_number(regularization_error)},
      {"regularization_error_method", quoted(regularization_error_method)},
      {"picard_iterations", count(picard_iterations)},
      {"newton_iterations", count(newton_iterations)},
      {"newton_iterations_last_stage", count(newton_iterations_last_stage)},
      {"linear_solves", count(linear_solves)},
      {"linear_iterations", count(linear_iterations)},
      {"final_residual", json_number(final_residual)},
      {"roundoff_floor", json_number(roundoff_floor)},
      {"roundoff_bound", json_number(roundoff_bound)},
      {"convergence_test", quoted(convergence_test)},
      {"ic_clamped_points", count(ic_clamped_points)},
      {"nonlinear_solve_time", json_number(nonlinear_solve_time)},
      {"linear_solve_time", json_number(linear_solve_time)},
      {"continuation_stages", count(continuation_stages)},
      {"linear_solver", quoted(linear_solver)},
      {"amg_setups", count(amg_setups)},
      {"truncated_linear_solves", count(truncated_linear_solves)},
      {"energy_steps", count(energy_steps)},
      {"energy_fallbacks", count(energy_fallbacks)},
      {"final_nonlinear_solve_time", json_number(final_nonlinear_solve_time)},
      {"one_linear_solve_time", json_number(one_linear_solve_time)},
      {"final_nonlinear_solve_cpu_time",
       json_number(final_nonlinear_solve_cpu_time)},
      {"one_linear_solve_cpu_time", json_number(one_linear_solve_cpu_time)},
      {"one_linear_solve_iterations", count(one_linear_solve_iterations)},
      {"wall_time", json_number(wall_time)}};
    // A scene whose quantities have other names (the chute's centre
    // velocity and plug half-width) also gets keys of those names; the
    // generic keys stay for every scene, so that readers need not know it.
    const SummaryNames generic;
    if (names.velocity != generic.velocity)
      {
        fields.emplace_back(key_of(names.velocity),
                            json_number(surface_velocity));
        fields.emplace_back("reference_" + key_of(names.velocity),
                            json_number(reference_surface_velocity));
      }
    if (names.plug != generic.plug)
      {
        fields.emplace_back(key_of(names.plug), json_number(plug_thickness));
        fields.emplace_back("reference_" + key_of(names.plug),
                            json_number(reference_plug_thickness));
      }
    std::string out = "{\n";
    for (std::size_t i = 0; i < fields.size(); ++i)
      out += "  \"" + fields[i].first + "\": " + fields[i].second +
             (i + 1 < fields.size() ? ",\n" : "\n");
    return out + "}\n";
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
    out << "  converged " << (converged ? "yes" : "NO");
    if (converged && converged_at_roundoff_floor)
      out << " (to the round-off floor " << std::setprecision(3)
          << roundoff_floor << std::setprecision(6) << ")";
    out << ", flowing " << (flowing ? "yes" : "no")
        << ", |R|/|F| = " << final_residual << "\n"
        << "  Picard " << picard_iterations << ", Newton " << newton_iterations
        << " (last stage " << newton_iterations_last_stage << "), "
        << linear_solves << " linear solves, " << linear_iterations
        << " CG iterations\n"
        << "  flux " << flux << ", " << names.velocity << " "
        << surface_velocity << " m/s, " << names.plug << " " << plug_thickness
        << " m";
    if (plug_method == "equilibrium")
      out << " (from the equilibrium stress; the finite-element stress gives "
          << plug_thickness_from_solution << " m)";
    else if (!plug_method.empty())
      out << " (from the " << plug_method << ")";
    out << "\n";
    if (!reference.empty())
      {
        out << "  reference (" << reference << "): ";
        if (reference_l2_error)
          out << "relative L2 error " << *reference_l2_error << ", ";
        out << names.velocity << " " << reference_surface_velocity << ", "
            << names.plug << " " << reference_plug_thickness << "\n";
      }
    if (regularization_error)
      out << "  regularization error (epsilon = " << epsilon
          << (accuracy > 0 ?
                ", chosen for the accuracy target " + format_number(accuracy) :
                std::string())
          << ", no mesh removes it): " << std::setprecision(3)
          << *regularization_error << std::setprecision(6) << " ("
          << regularization_error_method << ")\n";
    out << "  time: nonlinear solve " << nonlinear_solve_time
        << " s (linear solves " << linear_solve_time << " s), wall "
        << wall_time << " s\n";
    if (one_linear_solve_time > 0)
      out << "  final mesh: nonlinear solve " << final_nonlinear_solve_time
          << " s = " << final_nonlinear_solve_time / one_linear_solve_time
          << " x one linear solve (assembly + "
          << (linear_solver == "direct" ? "factorization" : "AMG + CG") << ", "
          << one_linear_solve_time << " s; CPU time ratio "
          << final_nonlinear_solve_cpu_time / one_linear_solve_cpu_time << "); "
          << continuation_stages << " epsilon stage(s), "
          << (linear_solver == "direct" ?
                "direct linear solves" :
                std::to_string(amg_setups) + " AMG setup(s)")
          << "\n";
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
