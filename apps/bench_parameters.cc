#include "bench_parameters.h"

#include <deal.II/base/utilities.h>

#include "parameter_file.h"

namespace cohflow::apps
{
  using dealii::ParameterHandler;
  namespace Patterns = dealii::Patterns;

  namespace
  {
    std::string
    factor_name(unsigned int k)
    {
      return "Factor " + std::to_string(k + 1);
    }

    std::vector<std::string>
    list(const std::string &text)
    {
      std::vector<std::string> items;
      for (const auto &s : dealii::Utilities::split_string_list(text, ','))
        if (!s.empty())
          items.push_back(s);
      return items;
    }
  } // namespace


  void
  StudyParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Study");
    prm.declare_entry("Kind",
                      "accuracy",
                      Patterns::Selection("accuracy|kernels"),
                      "accuracy: run the scene at every setting of the "
                      "factors and measure error against CPU time; kernels: "
                      "run the Google Benchmark programs of subsection "
                      "Kernels with the machine's description");
    prm.declare_entry("Title", "", Patterns::Anything(), "for the figures");
    prm.declare_entry("Verb",
                      "shear",
                      Patterns::Selection("shear|flow"),
                      "the verb that runs the scene");
    prm.declare_entry("Scene",
                      "",
                      Patterns::FileName(),
                      "the scene's parameter file (relative to the working "
                      "directory, as every file a parameter file names)");
    prm.declare_entry("Design",
                      "one at a time",
                      Patterns::Selection("one at a time|grid"),
                      "one at a time: the reference (every factor at its "
                      "first value) and each other value of each factor "
                      "with the rest at the reference; grid: every "
                      "combination");
    prm.declare_entry(
      "Quantities",
      "q_over_p",
      Patterns::List(Patterns::Anything(), 1),
      "what is measured: keys of the run's summary.json (a shear run's "
      "steady-state quantities, e.g. q_over_p, packing_fraction, with their "
      "standard errors; a flow run's numbers, e.g. reference_l2_error, "
      "surface_velocity)");
    prm.declare_entry("Reference",
                      "first values",
                      Patterns::Selection("first values|reported"),
                      "first values: errors against the setting with every "
                      "factor at its first value (list the most accurate "
                      "first); reported: the quantities are errors the runs "
                      "report (a flow against its closed-form reference)");
    prm.declare_entry("Cost",
                      "run",
                      Patterns::Selection("run|run and calibration"),
                      "run: the CPU time of each setting's run; run and "
                      "calibration: plus that of the DEM cells behind a "
                      "flow's rheology table (a study over tables: what "
                      "the whole pipeline costs)");
    prm.leave_subsection();
  }


  void
  StudyParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Study");
    kind                   = prm.get("Kind");
    title                  = prm.get("Title");
    verb                   = prm.get("Verb");
    design                 = prm.get("Design");
    quantities             = list(prm.get("Quantities"));
    reported_errors        = prm.get("Reference") == "reported";
    with_calibration_cost  = prm.get("Cost") == "run and calibration";
    const std::string file = prm.get("Scene");
    prm.leave_subsection();
    if (kind != "accuracy")
      return;
    if (file.empty())
      throw ParameterError({"Study"},
                           "Scene",
                           "an accuracy study needs a scene");
    scene = std::filesystem::absolute(file);
    if (!std::filesystem::is_regular_file(scene))
      throw ParameterError({"Study"},
                           "Scene",
                           "the scene '" + scene.string() + "' does not exist");
    if (title.empty())
      title = scene.stem().string();
  }


  void
  KernelParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Kernels");
    prm.declare_entry("Programs",
                      "bench_nlgs_sweep",
                      Patterns::List(Patterns::Anything(), 1),
                      "Google Benchmark programs of the build's bench/ "
                      "directory (bench_nlgs_sweep, bench_shear_cost, ...)");
    prm.declare_entry("Filter",
                      "",
                      Patterns::Anything(),
                      "--benchmark_filter regex (empty: all)");
    prm.declare_entry("Repetitions",
                      "3",
                      Patterns::Integer(1, 100),
                      "repetitions of each benchmark (medians reported)");
    prm.declare_entry("Minimum time",
                      "0.5",
                      Patterns::Double(0.001, 3600),
                      "seconds each benchmark runs at least per repetition");
    prm.leave_subsection();
  }


  void
  KernelParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Kernels");
    programs    = list(prm.get("Programs"));
    filter      = prm.get("Filter");
    repetitions = prm.get_integer("Repetitions");
    min_time    = prm.get_double("Minimum time");
    prm.leave_subsection();
  }


  void
  BenchParameters::declare_parameters(ParameterHandler &prm)
  {
    StudyParameters::declare_parameters(prm);
    for (unsigned int k = 0; k < max_factors; ++k)
      {
        prm.enter_subsection(factor_name(k));
        prm.declare_entry("Label",
                          "",
                          Patterns::Anything(),
                          "short name in the points' labels (default: the "
                          "entry's name)");
        prm.declare_entry("Parameter",
                          "",
                          Patterns::Anything(),
                          "the scene's entry, Subsection/Entry (e.g. "
                          "Numerics/Time step); empty: factor unused");
        prm.declare_entry("Values",
                          "",
                          Patterns::List(Patterns::Anything(), 0),
                          "its values, the most accurate first");
        prm.leave_subsection();
      }
    KernelParameters::declare_parameters(prm);
  }


  void
  BenchParameters::parse_parameters(ParameterHandler &prm)
  {
    study.parse_parameters(prm);
    kernels.parse_parameters(prm);
    factors.clear();
    for (unsigned int k = 0; k < max_factors; ++k)
      {
        prm.enter_subsection(factor_name(k));
        FactorParameters  f;
        const std::string path = prm.get("Parameter");
        f.values               = list(prm.get("Values"));
        f.label                = prm.get("Label");
        prm.leave_subsection();
        if (path.empty())
          continue;
        const auto parts = dealii::Utilities::split_string_list(path, '/');
        f.entry          = parts.back();
        f.subsection.assign(parts.begin(), parts.end() - 1);
        if (f.label.empty())
          f.label = f.entry;
        if (f.values.empty())
          throw ParameterError({factor_name(k)},
                               "Values",
                               "factor '" + path +
                                 "' needs at least one value");
        factors.push_back(f);
      }
    if (study.kind == "accuracy" && factors.empty())
      throw ParameterError({factor_name(0)},
                           "Parameter",
                           "an accuracy study needs at least one factor");
  }


  namespace
  {
    /// A file's stem (a table's name), any other value as it is.
    std::string
    short_value(const std::string &value)
    {
      return value.find('/') == std::string::npos ?
               value :
               std::filesystem::path(value).stem().string();
    }

    StudySetting
    setting_of(const BenchParameters &p, std::vector<std::size_t> values)
    {
      StudySetting s{std::move(values), "", ""};
      for (std::size_t f = 0; f < p.factors.size(); ++f)
        if (s.value_of_factor[f] != 0 || p.study.design == "grid")
          s.label += (s.label.empty() ? "" : " ") + p.factors[f].label + "=" +
                     short_value(p.factors[f].values[s.value_of_factor[f]]);
      if (s.label.empty())
        s.label = "reference";
      for (const char c : s.label)
        s.directory_name += (c == ' ' || c == '/') ? '_' : c;
      return s;
    }
  } // namespace


  std::vector<StudySetting>
  study_settings(const BenchParameters &p)
  {
    const std::size_t         n = p.factors.size();
    std::vector<StudySetting> settings;
    if (p.study.design == "grid")
      {
        std::vector<std::size_t> index(n, 0);
        while (true)
          {
            settings.push_back(setting_of(p, index));
            std::size_t f = n;
            while (f-- > 0 && ++index[f] == p.factors[f].values.size())
              index[f] = 0;
            if (f == std::size_t(-1))
              break;
          }
        return settings;
      }
    settings.push_back(setting_of(p, std::vector<std::size_t>(n, 0)));
    for (std::size_t f = 0; f < n; ++f)
      for (std::size_t v = 1; v < p.factors[f].values.size(); ++v)
        {
          std::vector<std::size_t> index(n, 0);
          index[f] = v;
          settings.push_back(setting_of(p, index));
        }
    return settings;
  }
} // namespace cohflow::apps
