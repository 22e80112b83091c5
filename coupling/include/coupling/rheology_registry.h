#pragma once

// Run-time selection of a rheology by name (ASPECT-style plugins, LAMMPS's
// one registration table): "set Model = cohesive mu(I)".

#include <coupling/rheology.h>
#include <coupling/rheology_table.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace cohflow::coupling
{
  /// What a tabulated law answers outside its table (rheology_tabulated.h).
  enum class OutOfRangePolicy
  {
    error,      ///< throw TableRangeError naming the table and the query
    clamp,      ///< the value at the nearest covered (I, eta)
    closed_form ///< the table's own fitted closed-form law
  };

  /// "error" | "clamp" | "closed form".
  std::string
  to_string(OutOfRangePolicy policy);
  /// Inverse of to_string(); throws std::invalid_argument.
  OutOfRangePolicy
  out_of_range_policy_from_name(const std::string &name);

  /// The "DEM table" law: which table, and what it answers outside it.
  struct TableLawSettings
  {
    std::filesystem::path file;
    OutOfRangePolicy      out_of_range = OutOfRangePolicy::clamp;
    /// The material of a table that does not record it (written before it
    /// was recorded): apps/ reads it from the table's campaign parameters.
    /// Empty: such a table's law has no material().
    std::function<std::optional<GrainMaterial>(const RheologyTable &)>
      unrecorded_material;
  };

  /// The material of @p table: recorded, else what @p settings say of a
  /// table that does not record it.
  std::optional<GrainMaterial>
  material_of(const RheologyTable &table, const TableLawSettings &settings);

  /// Everything a factory may use; each law reads the fields it needs.
  struct RheologyParameters
  {
    GrainProperties      grains;
    RheologyCoefficients coefficients;
    TableLawSettings     table;
  };

  using RheologyFactory =
    std::function<std::unique_ptr<Rheology>(const RheologyParameters &)>;

  /// Thrown for a name no law is registered under; what() lists the names.
  class UnknownRheology : public std::invalid_argument
  {
  public:
    using std::invalid_argument::invalid_argument;
  };

  /// The law registered under @p name, built from @p parameters (validated
  /// first: std::invalid_argument for unphysical values).
  std::unique_ptr<Rheology>
  create_rheology(const std::string        &name,
                  const RheologyParameters &parameters);

  /// Registered names, in registration order; the built-in laws are
  /// "mu(I)", "constant cohesion", "cohesive mu(I)" and "DEM table".
  std::vector<std::string>
  rheology_names();

  /// One-line description of a registered law ("" if unknown).
  std::string
  rheology_description(const std::string &name);

  /// "mu(I)|constant cohesion|cohesive mu(I)" (for a Selection pattern).
  std::string
  rheology_name_list(const std::string &separator = "|");
} // namespace cohflow::coupling
