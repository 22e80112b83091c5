#pragma once

// Adhesion rules: which pairs may pull. The shifted Signorini graph (tension
// down to -f_c, docs/dem_engine.md) applies to a pair only while its rule
// calls it "at contact". The engine consults its rule once per contact and
// step, when it builds the contact problem and when it stores the impulses;
// the NLGS sweep only reads the cohesion f_c h the build wrote.
//
// A new rule is an enumerator here plus, in adhesion_rules.cc, its class and
// its row of the table; the row's name is what parameter files (the options
// of "Adhesion rule"), checkpoints and results call it.

#include <dem/enum_names.h>

#include <limits>
#include <vector>

namespace cohflow::dem
{
  /// The rules (classes in adhesion_rules.cc). The value is the code in the
  /// engine's checkpoint: never renumber.
  enum class AdhesionRule : unsigned int
  {
    /// Any pair within the gap tolerance, open or not (captures open pairs).
    gap_tolerance = 0,
    /// Bonded by a touch until the gap exceeds the break distance.
    contact_history = 1,
    /// Contact history with the bond held at its reference gap.
    held_bond = 2
  };

  /// The rule of every run before the rule was a choice (engine checkpoints
  /// v3, shear-cell checkpoints and campaigns that predate the parameter):
  /// what they resume under.
  constexpr AdhesionRule adhesion_rule_before_rules_existed =
    AdhesionRule::gap_tolerance;

  /// A pair's bond state (the engine's PairArrays::bond_gap) is the smallest
  /// mid-step gap since the bond formed (<= 0), or one of these two.
  constexpr double unbonded = std::numeric_limits<double>::infinity();
  /// Broke while the pair still overlapped: it may not bond again before it
  /// opens or is pressed.
  constexpr double broken_bond = -std::numeric_limits<double>::infinity();

  /// What a rule decides for one pair each step. @p range is the rule's gap
  /// (enable_adhesion()): its gap tolerance or its break distance.
  class AdhesionLaw
  {
  public:
    virtual ~AdhesionLaw() = default;

    /// Whether a contact at mid-step @p gap pulls this step, given its
    /// pair's @p bond_gap.
    virtual bool
    pulls(double gap, double bond_gap, double range) const = 0;

    /// The gap the Signorini condition lets a contact that pulls this step
    /// close (its anticipated approach is this over theta h); @p plain is
    /// the one of every other contact.
    virtual double
    signorini_gap(double /*gap*/, double /*bond_gap*/, double plain) const
    {
      return plain;
    }

    /// The pair's bond after the solve of its contact at mid-step @p gap;
    /// @p held: the contact ended the step compressed or pulling. A rule
    /// without memory leaves every pair unbonded.
    virtual double
    bond_after_step(double bond_gap, double /*gap*/, bool /*held*/) const
    {
      return bond_gap;
    }

    /// What the range is under this rule, for the run log.
    virtual const char *
    range_meaning() const = 0;
  };

  /// One row of the rule table.
  struct AdhesionRuleRow
  {
    AdhesionRule       value;
    const char        *name;
    const AdhesionLaw *law;
  };

  /// "gap tolerance", "contact history", "held bond": the table's names.
  template <>
  struct EnumNames<AdhesionRule>
  {
    static constexpr const char *noun = "adhesion rule";
    static const std::vector<AdhesionRuleRow> &
    rows();
  };

  /// The law of @p rule (from the table); throws std::invalid_argument for
  /// a value without a row.
  const AdhesionLaw &
  adhesion_law(AdhesionRule rule);
} // namespace cohflow::dem
