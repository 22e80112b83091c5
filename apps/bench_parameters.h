#pragma once

// Parameter-file glue for `cohflow bench`: a study file says which scene
// to vary (a `shear` or `flow` parameter file), which of its parameters
// (the factors) over which values, how to combine them, and what to
// measure; or which kernel benchmarks to run. docs/accuracy.md.

#include <deal.II/base/parameter_handler.h>

#include <filesystem>
#include <string>
#include <vector>

namespace cohflow::apps
{
  /// subsection Study
  struct StudyParameters
  {
    std::string              kind = "accuracy"; ///< accuracy | kernels
    std::string              verb = "shear";    ///< shear | flow
    std::filesystem::path    scene;             ///< absolute after parsing
    std::string              design = "one at a time"; ///< or grid
    std::vector<std::string> quantities;
    bool reported_errors = false; ///< the quantities are the runs' errors
    /// The cost adds the DEM cells behind a flow's rheology table.
    bool        with_calibration_cost = false;
    std::string title;

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  /// subsection Factor N: one parameter of the scene and its values, the
  /// first the most accurate (the reference's).
  struct FactorParameters
  {
    std::string              label;      ///< short name in point labels
    std::vector<std::string> subsection; ///< of the scene file
    std::string              entry;
    std::vector<std::string> values;

    bool
    used() const
    {
      return !entry.empty();
    }
  };

  /// subsection Kernels: the Google Benchmark programs to run.
  struct KernelParameters
  {
    std::vector<std::string> programs;
    std::string              filter;
    unsigned int             repetitions = 3;
    double                   min_time    = 0.5; ///< s per benchmark

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  struct BenchParameters
  {
    static constexpr unsigned int max_factors = 4;

    StudyParameters               study;
    std::vector<FactorParameters> factors; ///< the used ones
    KernelParameters              kernels;

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  /// One setting of a study: a value index per factor.
  struct StudySetting
  {
    std::vector<std::size_t> value_of_factor;
    std::string              label; ///< "reference" or "h=5e-3 tol=1e-4"
    std::string              directory_name;
  };

  /// The settings the design asks for, the reference (every factor at its
  /// first value) first. One at a time: each other value of each factor
  /// with the rest at the reference's; grid: every combination.
  std::vector<StudySetting>
  study_settings(const BenchParameters &parameters);
} // namespace cohflow::apps
