#include <coupling/fits.h>
#include <coupling/rheology_registry.h>
#include <coupling/rheology_tabulated.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace cohflow::coupling
{
  namespace
  {
    // Eq. 6 alone: tau = mu(I) p.
    StressState
    frictional_state(const RheologyCoefficients &c, double I, double p)
    {
      StressState s;
      s.inertial_number = I;
      s.friction        = mu_of_I(c, I);
      s.shear_stress    = s.friction * p;
      s.dtau_dI         = dmu_dI(c, I) * p;
      return s;
    }

    void
    require_positive_pressure(double p)
    {
      if (!(p > 0) || !std::isfinite(p))
        throw std::domain_error(
          "rheology queried at pressure p = " + std::to_string(p) +
          " (must be > 0; clamp at a free surface)");
    }

    class MuI : public Rheology
    {
    public:
      explicit MuI(const RheologyParameters &prm)
        : Rheology(prm.grains)
        , coeff(prm.coefficients)
      {}

      std::string
      name() const override
      {
        return "mu(I)";
      }

      bool
      cohesive() const override
      {
        return false;
      }

      const RheologyCoefficients &
      coefficients() const override
      {
        return coeff;
      }

      StressState
      at_inertial_number(double I, double p) const override
      {
        require_positive_pressure(p);
        return frictional_state(coeff, I, p);
      }

    private:
      RheologyCoefficients coeff;
    };

    // tau = mu(I) p + c with a constant c: the Bingham-like law behind the
    // closed-form plug thickness c/(rho_b g cos(theta)(tan(theta) - mu1)).
    class ConstantCohesion : public MuI
    {
    public:
      using MuI::MuI;

      std::string
      name() const override
      {
        return "constant cohesion";
      }

      bool
      cohesive() const override
      {
        return coefficients().cohesion > 0;
      }

      StressState
      at_inertial_number(double I, double p) const override
      {
        StressState s = MuI::at_inertial_number(I, p);
        s.cohesion    = coefficients().cohesion;
        s.shear_stress += s.cohesion;
        return s;
      }
    };

    // Paper eqs. 4, 6, 7, 8 with eta = fc/(p d) from the local pressure.
    class CohesiveMuI : public MuI
    {
    public:
      /// @p label names where the coefficients came from (the summary and
      /// the plots say it); coefficients fitted to a table are @p measured
      /// on that table's material.
      explicit CohesiveMuI(const RheologyParameters &prm,
                           std::string               label = "cohesive mu(I)",
                           std::optional<GrainMaterial> measured_on = {},
                           bool                         fitted      = false)
        : MuI(prm)
        , label(std::move(label))
        , measured_on(std::move(measured_on))
        , fitted(fitted)
      {}

      std::string
      name() const override
      {
        return label;
      }

      std::optional<GrainMaterial>
      material() const override
      {
        return measured_on;
      }

      bool
      measured() const override
      {
        return fitted;
      }

      bool
      cohesive() const override
      {
        return grain.adhesion_force > 0 && coefficients().k0 > 0;
      }

      StressState
      at_inertial_number(double I, double p) const override
      {
        StressState s = MuI::at_inertial_number(I, p);
        if (!cohesive()) // effects on demand: no adhesion, no cohesive terms
          return s;
        const RheologyCoefficients &c = coefficients();
        s.adhesion_index   = grain.adhesion_force / (p * grain.diameter);
        const double scale = 1 / std::sqrt(1 + c.alpha * s.adhesion_index);
        double       Ic    = I * scale;
        double       dIc   = scale;
        if (Ic > c.max_cohesive_inertial_number)
          {
            Ic           = c.max_cohesive_inertial_number;
            dIc          = 0;
            s.ic_clamped = true;
          }
        s.cohesive_inertial_number = Ic;
        // c = p k0 eta / D = k0 fc/d / D: set by the adhesion force, with
        // the pressure entering only through Ic.
        const double D    = 1 - c.beta * std::log1p(-Ic);
        const double dD   = c.beta / (1 - Ic) * dIc;
        s.cohesion        = p * c.k0 * s.adhesion_index / D;
        const double dc   = -s.cohesion / D * dD;
        const double mu   = s.friction;
        const double cphi = std::sqrt(1 - mu * mu);
        const double dmu  = dmu_dI(c, I);
        s.shear_stress += s.cohesion * cphi;
        s.dtau_dI += dc * cphi - s.cohesion * mu / cphi * dmu;
        return s;
      }

    private:
      std::string                  label;
      std::optional<GrainMaterial> measured_on;
      bool                         fitted;
    };

    /// "DEM table fit": the law above with the table's fitted coefficients.
    std::unique_ptr<Rheology>
    make_fitted_table_rheology(const RheologyParameters &parameters)
    {
      const auto &file = required_table_file(parameters, "DEM table fit");
      const RheologyTable table  = read_table(file); // names the file
      RheologyParameters  fitted = parameters;
      try
        {
          fitted.coefficients = fitted_coefficients(table);
        }
      catch (const TableError &e)
        {
          throw TableError("rheology table '" + file.string() +
                           "': " + e.what());
        }
      fitted.coefficients.max_cohesive_inertial_number =
        parameters.coefficients.max_cohesive_inertial_number;
      return std::make_unique<CohesiveMuI>(fitted,
                                           "cohesive mu(I) fitted in " +
                                             file.string(),
                                           material_of(table, parameters.table),
                                           true);
    }

    struct Entry
    {
      std::string     name;
      std::string     description;
      RheologyFactory factory;
    };

    /// The one table of laws: a new law is one entry here.
    const std::vector<Entry> &
    table()
    {
      static const std::vector<Entry> entries = [] {
        std::vector<Entry> e;
        e.push_back({"mu(I)",
                     "cohesionless mu(I) (paper eq. 6)",
                     [](const RheologyParameters &p) {
                       return std::make_unique<MuI>(p);
                     }});
        e.push_back({"constant cohesion",
                     "mu(I) p plus a constant cohesion c",
                     [](const RheologyParameters &p) {
                       return std::make_unique<ConstantCohesion>(p);
                     }});
        e.push_back(
          {"cohesive mu(I)",
           "closed-form cohesive law (paper eqs. 4, 6-8), eta = fc/(p d)",
           [](const RheologyParameters &p) {
             return std::make_unique<CohesiveMuI>(p);
           }});
        e.push_back({"DEM table",
                     "tau = p (q/p)(I, eta) interpolated in a cohflow rheology "
                     "table ('Table file'; monotone cubic in ln I, linear in "
                     "eta, 'Out of range' policy, coverage and standard error "
                     "in the summary)",
                     make_tabulated_rheology});
        e.push_back({"DEM table fit",
                     "the closed-form cohesive law (paper eqs. 4, 6-8) with "
                     "the coefficients fitted into a cohflow rheology table "
                     "('Table file'; refused if its fits are missing or "
                     "failed)",
                     make_fitted_table_rheology});
        // The on-the-fly law proper is built by the flow's calibration
        // loop (apps/, coupling/on_the_fly.h) round by round, from a table
        // that grows; what the registry builds is its prior, the law of
        // the queries no cell answers yet.
        e.push_back(
          {"on the fly",
           "DEM shear cells computed where the solve needs them, into "
           "'Table file' (subsection On the fly); queries the table cannot "
           "answer yet use the closed-form cohesive law of these "
           "coefficients (the prior)",
           [](const RheologyParameters &p) {
             return std::make_unique<CohesiveMuI>(p,
                                                  "on the fly (prior: "
                                                  "cohesive mu(I))");
           }});
        return e;
      }();
      return entries;
    }
  } // namespace

  std::string
  to_string(OutOfRangePolicy policy)
  {
    switch (policy)
      {
        case OutOfRangePolicy::error:
          return "error";
        case OutOfRangePolicy::clamp:
          return "clamp";
        case OutOfRangePolicy::closed_form:
          return "closed form";
      }
    return "";
  }

  OutOfRangePolicy
  out_of_range_policy_from_name(const std::string &name)
  {
    for (auto p : {OutOfRangePolicy::error,
                   OutOfRangePolicy::clamp,
                   OutOfRangePolicy::closed_form})
      if (to_string(p) == name)
        return p;
    throw std::invalid_argument("unknown out-of-range policy '" + name +
                                "' (error, clamp, closed form)");
  }

  std::optional<GrainMaterial>
  material_of(const RheologyTable &table, const TableLawSettings &settings)
  {
    if (table.provenance.material || !settings.unrecorded_material)
      return table.provenance.material;
    return settings.unrecorded_material(table);
  }

  std::unique_ptr<Rheology>
  create_rheology(const std::string &name, const RheologyParameters &parameters)
  {
    for (const auto &e : table())
      if (e.name == name)
        {
          validate(parameters.grains, parameters.coefficients);
          return e.factory(parameters);
        }
    throw UnknownRheology("unknown rheology '" + name +
                          "'; registered: " + rheology_name_list(", "));
  }

  std::vector<std::string>
  rheology_names()
  {
    std::vector<std::string> names;
    for (const auto &e : table())
      names.push_back(e.name);
    return names;
  }

  std::string
  rheology_description(const std::string &name)
  {
    for (const auto &e : table())
      if (e.name == name)
        return e.description;
    return "";
  }

  std::string
  rheology_name_list(const std::string &separator)
  {
    std::string out;
    for (const auto &e : table())
      out += (out.empty() ? "" : separator) + e.name;
    return out;
  }
} // namespace cohflow::coupling
