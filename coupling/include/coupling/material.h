#pragma once

// The granular material a rheology is measured for: the grains (size ratio,
// size distribution, friction) and the adhesion law at contact (its rule and
// break distance delta). delta is a material parameter like mu_s: the range
// over which a bond resists opening, so that its breaking work is fc delta,
// and the cohesive rheology depends on it. Cells of different materials are
// never merged into one table or fitted together, and whatever consumes a
// table (a continuum flow, a DEM comparison) says which material it inherits.

#include <stdexcept>
#include <string>
#include <vector>

namespace cohflow::dem
{
  struct ShearCellParameters;
  struct GravityFlowParameters;
} // namespace cohflow::dem

namespace cohflow::coupling::hdf5
{
  class Group;
}

namespace cohflow::coupling
{
  struct GrainMaterial
  {
    double      size_ratio = 0; ///< d_max / d_min
    std::string size_distribution;
    double      friction = 0; ///< mu_s
    std::string adhesion_rule;
    double      break_distance = 0; ///< delta, in mean diameters

    bool
    operator==(const GrainMaterial &other) const;

    bool
    operator!=(const GrainMaterial &other) const
    {
      return !(*this == other);
    }
  };

  /// The material of a shear cell.
  GrainMaterial
  material_of(const dem::ShearCellParameters &cell);

  /// The material of a gravity-driven DEM flow (the same grains' fields).
  GrainMaterial
  material_of(const dem::GravityFlowParameters &cell);

  /// The material as a JSON object (indented as a summary's member).
  std::string
  material_json(const GrainMaterial &material);

  /// One line: "size ratio 10 (uniform area), mu_s 0.4, adhesion rule
  /// 'contact history', break distance 0.0001 d".
  std::string
  describe(const GrainMaterial &material);

  /// What differs between @p a and @p b, one entry per field, each naming
  /// both values ("break distance 0.0001 d (table) against 0.001 d (scene)"
  /// with @p a_name = "table", @p b_name = "scene"); empty if none.
  std::vector<std::string>
  differences(const GrainMaterial &a,
              const GrainMaterial &b,
              const std::string   &a_name,
              const std::string   &b_name);

  /// Thrown when results of two materials would be combined.
  class MaterialMismatch : public std::invalid_argument
  {
  public:
    using std::invalid_argument::invalid_argument;
  };

  /// Throws MaterialMismatch listing the differences when @p a != @p b;
  /// @p what says what was attempted ("resume the campaign").
  void
  require_same_material(const GrainMaterial &a,
                        const std::string   &a_name,
                        const GrainMaterial &b,
                        const std::string   &b_name,
                        const std::string   &what);

  /// The material as attributes of @p group (a table's or a shear run's
  /// /material), and back.
  void
  write_material(const hdf5::Group &group, const GrainMaterial &material);

  GrainMaterial
  read_material(const hdf5::Group &group);
} // namespace cohflow::coupling
