#include "calibrate_parameters.h"

#include <deal.II/base/utilities.h>

#include <coupling/version.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <thread>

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
      out.precision(10);
      out << x;
      return out.str();
    }

    std::vector<double>
    doubles(const std::string &list)
    {
      std::vector<double> x;
      for (const auto &s : dealii::Utilities::split_string_list(list, ','))
        x.push_back(dealii::Utilities::string_to_double(s));
      return x;
    }

    /// n values log-spaced between the first and the last of @p x.
    std::vector<double>
    log_spaced(const std::vector<double> &x, unsigned int n)
    {
      std::vector<double> out;
      for (unsigned int k = 0; k < n; ++k)
        out.push_back(x.front() *
                      std::pow(x.back() / x.front(), double(k) / (n - 1)));
      return out;
    }

    void
    require_increasing(const std::vector<double> &x, const std::string &entry)
    {
      for (std::size_t k = 1; k < x.size(); ++k)
        if (!(x[k] > x[k - 1]))
          throw ParameterError({"Campaign"},
                               entry,
                               "the values must be strictly increasing (" +
                                 str(x[k - 1]) + " is followed by " +
                                 str(x[k]) + ")");
    }
  } // namespace

  void
  CampaignParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Campaign");
    prm.declare_entry(
      "Inertial numbers",
      "0.001, 0.003, 0.01, 0.03, 0.1, 0.35",
      Patterns::List(Patterns::Double(1e-5, 1), 1),
      "Target I of the grid, increasing (they replace Loading/Inertial "
      "number). With Log-spaced points > 0 only the first and the last "
      "count.");
    prm.declare_entry("Log-spaced points",
                      "0",
                      Patterns::Integer(0, 1000),
                      "0: use Inertial numbers as listed; n >= 2: n values "
                      "log-spaced between the first and last of them.");
    prm.declare_entry("Adhesion indices",
                      "0, 5, 10, 15, 20",
                      Patterns::List(Patterns::Double(0, 1000), 1),
                      "Target eta of the grid, increasing (they replace "
                      "Loading/Adhesion index). Include 0: mu(I), hence c/p, "
                      "is fitted from the eta = 0 cells.");
    prm.declare_entry("Shear strains",
                      "",
                      Patterns::List(Patterns::Double(1e-3, 1e6), 0),
                      "Shear strain of the cells at each I (as many as the "
                      "I values; the paper: 10 at I = 1e-3 to 1000 at 0.35). "
                      "Run/Record interval and Measurements/Transient strain "
                      "scale with it. Empty: Run/Shear strain for all.");
    prm.declare_entry("Time steps",
                      "",
                      Patterns::List(Patterns::Double(1e-7, 1), 0),
                      "Time step (in t0) of the cells at each I (as many as "
                      "the I values): a constant strain per step h I keeps "
                      "the cost per unit strain flat across the grid. "
                      "h I < 0.01 is required. Empty: Numerics/Time step "
                      "for all.");
    prm.declare_entry("Replicas",
                      "1",
                      Patterns::Integer(1, 1000),
                      "Independent samples per grid point. Cell (i, j, r) "
                      "uses the seed Sample/Seed + (i n_eta + j) n_replicas "
                      "+ r.");
    prm.declare_entry("Number of threads",
                      "1",
                      Patterns::Integer(0, 1024),
                      "Cells run at once on this process (one per thread); "
                      "0: one per hardware thread. --jobs overrides it. "
                      "Under mpirun rank 0 runs this many, every other rank "
                      "one at a time.");
    prm.declare_entry("Fit not-converged cells",
                      "false",
                      Patterns::Bool(),
                      "Also fit points whose blocked errors or steady state "
                      "did not converge (short test campaigns); shear-banded "
                      "and failed points are never fitted.");
    prm.declare_entry("Maximum alpha",
                      "1",
                      Patterns::Double(1e-3, 100),
                      "Upper end of the search for alpha of Ic = I/sqrt(1 + "
                      "alpha eta).");
    prm.declare_entry("Figures",
                      "true",
                      Patterns::Bool(),
                      "Write the PNG figures (gnuplot) at the end.");
    prm.leave_subsection();
  }

  void
  CampaignParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Campaign");
    inertial_numbers           = doubles(prm.get("Inertial numbers"));
    const auto n_log           = prm.get_integer("Log-spaced points");
    adhesion_indices           = doubles(prm.get("Adhesion indices"));
    shear_strains              = doubles(prm.get("Shear strains"));
    time_steps                 = doubles(prm.get("Time steps"));
    replicas                   = prm.get_integer("Replicas");
    threads                    = prm.get_integer("Number of threads");
    fits.include_not_converged = prm.get_bool("Fit not-converged cells");
    fits.alpha_max             = prm.get_double("Maximum alpha");
    figures                    = prm.get_bool("Figures");
    prm.leave_subsection();

    if (n_log == 1)
      throw ParameterError({"Campaign"},
                           "Log-spaced points",
                           "1 point cannot span a range; use 0 or >= 2");
    require_increasing(inertial_numbers, "Inertial numbers");
    if (n_log >= 2)
      {
        if (inertial_numbers.size() < 2)
          throw ParameterError({"Campaign"},
                               "Inertial numbers",
                               "log spacing needs the first and the last I");
        inertial_numbers = log_spaced(inertial_numbers, n_log);
      }
    require_increasing(adhesion_indices, "Adhesion indices");
    if (!shear_strains.empty() &&
        shear_strains.size() != inertial_numbers.size())
      throw ParameterError({"Campaign"},
                           "Shear strains",
                           std::to_string(shear_strains.size()) +
                             " strains for " +
                             std::to_string(inertial_numbers.size()) +
                             " inertial numbers; give one per I or none");
    if (!time_steps.empty() && time_steps.size() != inertial_numbers.size())
      throw ParameterError({"Campaign"},
                           "Time steps",
                           std::to_string(time_steps.size()) +
                             " time steps for " +
                             std::to_string(inertial_numbers.size()) +
                             " inertial numbers; give one per I or none");
    if (threads == 0)
      threads = std::max(1u, std::thread::hardware_concurrency());
  }

  void
  CalibrateParameters::declare_parameters(ParameterHandler &prm)
  {
    ShearParameters::declare_parameters(prm);
    CampaignParameters::declare_parameters(prm);
  }

  void
  CalibrateParameters::parse_parameters(ParameterHandler &prm)
  {
    shear.parse_parameters(prm);
    campaign.parse_parameters(prm);
    const auto &c = campaign;
    for (std::size_t i = 0; i < c.inertial_numbers.size(); ++i)
      {
        const double h =
          c.time_steps.empty() ? shear.cell.time_step : c.time_steps[i];
        if (h * c.inertial_numbers[i] >= 0.01)
          throw ParameterError(
            {"Campaign"},
            c.time_steps.empty() ? "Inertial numbers" : "Time steps",
            "at I = " + str(c.inertial_numbers[i]) +
              " the strain per step h I = " + str(h * c.inertial_numbers[i]) +
              " must be below 0.01 (h = " + str(h) + ")");
      }
  }

  namespace
  {
    /// The first `set NAME = VALUE` line of subsection @p name that differs
    /// between @p prm and @p defaults, as (NAME, VALUE); empty if none.
    std::pair<std::string, std::string>
    first_changed_entry(const dealii::ParameterHandler &prm,
                        const dealii::ParameterHandler &defaults,
                        const std::string              &name,
                        const std::vector<std::string> &only = {})
    {
      std::istringstream now(subsection_text(prm, name)),
        then(subsection_text(defaults, name));
      for (std::string a, b; std::getline(now, a) && std::getline(then, b);)
        {
          const auto eq = a.find(" = ");
          if (a == b || a.rfind("set ", 0) != 0 || eq == std::string::npos)
            continue;
          std::string entry = a.substr(4, eq - 4);
          while (!entry.empty() && entry.back() == ' ')
            entry.pop_back();
          if (only.empty() ||
              std::find(only.begin(), only.end(), entry) != only.end())
            return {entry, a.substr(eq + 3)};
        }
      return {};
    }
  } // namespace

  void
  CalibrateParameters::refuse_what_calibrate_ignores(
    const dealii::ParameterHandler &prm) const
  {
    if (campaign.adhesion_indices.front() != 0)
      throw ParameterError(
        {"Campaign"},
        "Adhesion indices",
        "the grid has no eta = 0: mu(I), and hence c/p, is fitted from the "
        "eta = 0 cells, so the fits would fail after every cell ran; add 0");
    dealii::ParameterHandler defaults;
    declare_parameters(defaults);
    for (const auto &[section, entries] :
         std::vector<std::pair<std::string, std::vector<std::string>>>{
           {"Loading", {"Inertial number", "Adhesion index"}}, {"Output", {}}})
      if (const auto [entry, value] =
            first_changed_entry(prm, defaults, section, entries);
          !entry.empty())
        throw ParameterError(
          {section},
          entry,
          section + "/" + entry + " = " + value +
            " is a `cohflow shear` parameter that calibrate does not use (the "
            "grid, subsection Campaign, sets each cell's I and eta; no "
            "snapshots or pictures are written): is this a shear file? Run it "
            "with `cohflow shear`, or remove the line");
  }

  coupling::ShearCellSetup
  CalibrateParameters::cell_setup(std::size_t i_index) const
  {
    coupling::ShearCellSetup s;
    s.cell             = shear.cell;
    s.settings         = shear.measurements.settings;
    s.profile_bins     = shear.measurements.profile_bins;
    s.rules            = shear.measurements.rules;
    s.estimated_height = shear.estimated_height();
    if (!campaign.shear_strains.empty())
      {
        const double scale =
          campaign.shear_strains[i_index] / shear.cell.shear_strain;
        s.cell.shear_strain = campaign.shear_strains[i_index];
        s.cell.record_interval *= scale;
        s.rules.transient_strain *= scale;
      }
    if (!campaign.time_steps.empty())
      s.cell.time_step = campaign.time_steps[i_index];
    return s;
  }

  namespace
  {
    /// Sets "Section/Name" in @p prm.
    void
    set_entry(dealii::ParameterHandler &prm,
              const std::string        &key,
              const std::string        &value)
    {
      std::vector<std::string> path;
      std::stringstream        in(key);
      for (std::string part; std::getline(in, part, '/');)
        path.push_back(part);
      const std::string entry = path.back();
      path.pop_back();
      for (const auto &s : path)
        prm.enter_subsection(s);
      prm.set(entry, value);
      for (std::size_t k = 0; k < path.size(); ++k)
        prm.leave_subsection();
    }
  } // namespace

  std::optional<coupling::GrainMaterial>
  table_material(const coupling::RheologyTable &table)
  {
    const auto &p = table.provenance;
    if (p.material)
      return p.material;
    if (p.campaign_parameters.empty())
      return std::nullopt;
    dealii::ParameterHandler prm;
    CalibrateParameters::declare_parameters(prm);
    for (const auto &[key, value] : values_before_they_existed())
      set_entry(prm, key, value);
    try
      {
        // Entries the code no longer has are skipped: they are not
        // material.
        prm.parse_input_from_string(p.campaign_parameters, "", true);
        CalibrateParameters parameters;
        parameters.parse_parameters(prm);
        return coupling::material_of(parameters.shear.cell);
      }
    catch (const std::exception &)
      {
        // Not a campaign's parameter file (e.g. the closed-form table's
        // description): the material is not known.
        return std::nullopt;
      }
  }

  coupling::RheologyTable
  CalibrateParameters::new_table(const std::string &parameters_text) const
  {
    coupling::RheologyTable table(campaign.inertial_numbers,
                                  campaign.adhesion_indices,
                                  campaign.replicas);
    auto                   &p = table.provenance;
    p.campaign_parameters     = parameters_text;
    p.code_version            = coupling::code_version();
    p.git_revision            = coupling::git_revision();
    p.created                 = coupling::utc_now();
    p.base_seed               = shear.cell.seed;
    p.material                = coupling::material_of(shear.cell);
    return table;
  }
} // namespace cohflow::apps
