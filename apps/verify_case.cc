#include "verify_case.h"

#include <coupling/material.h>

#include <cmath>
#include <sstream>

#include "parameter_file.h"

namespace cohflow::apps
{
  using dealii::ParameterHandler;
  namespace Patterns = dealii::Patterns;

  namespace
  {
    std::string
    str(double x)
    {
      std::ostringstream out;
      out.precision(17);
      out << x;
      return out.str();
    }

    /// The DEM flow the continuum scene implies: its kind, slope,
    /// confinement and Bond number.
    void
    set_dem_loading(ParameterHandler                &dem,
                    const continuum::FlowGeometry   &g,
                    const coupling::GrainProperties &grains)
    {
      const double weight_scale =
        grains.density * g.gravity * grains.diameter; // rho_s g d
      dem.enter_subsection("Scene");
      if (g.scene == "inclined plane")
        {
          dem.set("Scene", "inclined plane");
          dem.set("Angle", str(g.angle));
        }
      else if (g.scene == "vertical chute")
        {
          dem.set("Scene", "vertical chute");
          dem.set("Confining stress", str(g.confining_pressure / weight_scale));
        }
      else
        {
          dem.leave_subsection();
          throw ParameterError({"Scene"},
                               "Scene",
                               "verify has DEM flows for 'inclined plane' "
                               "and 'vertical chute', not '" +
                                 g.scene + "'");
        }
      dem.set("Bond number",
              str(grains.adhesion_force / (weight_scale * grains.diameter)));
      dem.leave_subsection();
    }
  } // namespace

  void
  VerificationParameters::declare_parameters(ParameterHandler &prm)
  {
    const coupling::ComparisonRules d;
    prm.enter_subsection("Verification");
    prm.declare_entry("DEM result",
                      "",
                      Patterns::Anything(),
                      "A finished `cohflow dem-flow` output directory to "
                      "compare with (its parameters must be this case's "
                      "DEM flow); empty: run the DEM flow in <output>/dem, "
                      "or reuse the one finished there.");
    prm.declare_entry("Exclusion",
                      str(d.exclusion),
                      Patterns::Double(0, 100),
                      "Left out of the L2 error at the base, the free "
                      "surface and the walls, in d.");
    prm.declare_entry("Plug fraction",
                      str(d.plug_fraction),
                      Patterns::Double(0, 1),
                      "The DEM plug is where |du/dz| stays below this "
                      "fraction of its largest value.");
    prm.leave_subsection();
  }

  void
  VerificationParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Verification");
    dem_result          = prm.get("DEM result");
    rules.exclusion     = prm.get_double("Exclusion");
    rules.plug_fraction = prm.get_double("Plug fraction");
    prm.leave_subsection();
  }

  void
  VerifyParameters::declare_parameters(ParameterHandler &prm)
  {
    FlowParameters::declare_parameters(prm);
    prm.enter_subsection("DEM");
    DemFlowParameters::declare_parameters(prm, false);
    prm.leave_subsection();
    VerificationParameters::declare_parameters(prm);
  }

  void
  VerifyParameters::parse_parameters(ParameterHandler &prm)
  {
    flow.parse_parameters(prm);
    verification.parse_parameters(prm);
    verification.rules.chute = flow.scene.geometry.scene == "vertical chute";

    // The dem-flow parameter file: subsection DEM as written, plus the
    // loading the scene implies.
    ParameterHandler dem_prm;
    DemFlowParameters::declare_parameters(dem_prm);
    dem_prm.parse_input_from_string(subsection_text(prm, "DEM"));
    set_dem_loading(dem_prm, flow.scene.geometry, flow.grains.grains);
    std::ostringstream text;
    dem_prm.print_parameters(text, ParameterHandler::ShortPRM);
    dem_parameters_text = text.str();
    ParameterHandler defaults;
    DemFlowParameters::declare_parameters(defaults);
    std::ostringstream default_text;
    defaults.print_parameters(default_text, ParameterHandler::ShortPRM);
    dem_defaults_text = default_text.str();
    try
      {
        dem.parse_parameters(dem_prm);
      }
    catch (ParameterError &e)
      {
        e.subsection.insert(e.subsection.begin(), "DEM");
        throw;
      }

    // The table's grains must be the DEM flow's.
    if (const auto table = flow.law->material())
      {
        const auto ours = coupling::material_of(dem.cell);
        const auto differ =
          coupling::differences(*table, ours, "table", "DEM flow");
        if (!differ.empty())
          {
            std::string what;
            for (const auto &d : differ)
              what += (what.empty() ? "" : "; ") + d;
            // The entry that sets the first field that differs.
            const bool grains =
              table->size_ratio != ours.size_ratio ||
              table->size_distribution != ours.size_distribution ||
              table->friction != ours.friction;
            const std::string entry =
              table->size_ratio != ours.size_ratio ? "Maximum diameter" :
              table->size_distribution != ours.size_distribution ?
                                                     "Size distribution" :
              table->friction != ours.friction ? "Friction coefficient" :
              table->adhesion_rule != ours.adhesion_rule ?
                                                 "Adhesion rule" :
                                                 "Adhesion gap tolerance";
            throw ParameterError({"DEM", grains ? "Sample" : "Numerics"},
                                 entry,
                                 "the DEM flow's grains are not the table's, "
                                 "so the comparison would test another "
                                 "material: " +
                                   what);
          }
      }
  }
} // namespace cohflow::apps
