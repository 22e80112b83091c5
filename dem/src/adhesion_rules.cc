#include <dem/adhesion_rule.h>

#include <algorithm>
#include <stdexcept>

namespace cohflow::dem
{
  namespace
  {
    /// Any pair whose mid-step gap is within the tolerance, open or not.
    /// Open pairs within it are captured (pulled shut), so the results
    /// depend on h (docs/performance.md, adhesion-range study). Pairs keep
    /// no bonds.
    class GapTolerance final : public AdhesionLaw
    {
    public:
      bool
      pulls(double gap, double /*bond_gap*/, double range) const override
      {
        return gap <= range;
      }

      const char *
      range_meaning() const override
      {
        return "gap tolerance";
      }
    };

    /// A pair bonds when it touches or carries a compressive impulse and
    /// stays bonded until its gap exceeds the smallest gap of the bond (the
    /// overlap a Moreau-Jean collision leaves, or 0) by the break distance,
    /// whatever the step. Never-touched pairs never pull.
    class ContactHistory : public AdhesionLaw
    {
    public:
      bool
      pulls(double gap, double bond_gap, double range) const override
      {
        if (bond_gap == unbonded)
          return gap <= 0;              // touching: bonds now
        return gap <= bond_gap + range; // false once broken
      }

      double
      bond_after_step(double bond_gap, double gap, bool held) const override
      {
        // Measuring the break from the smallest gap (the overlap of the
        // collision that made the bond) keeps the adhesion range at the
        // break distance instead of that overlap, theta h u
        // (docs/performance.md, adhesion rule study).
        if (held)
          return std::min({bond_gap == broken_bond ? 0.0 : bond_gap, gap, 0.0});
        if (bond_gap != unbonded && gap <= 0)
          return broken_bond; // broke inside the overlap: no re-bonding there
        return unbonded;
      }

      const char *
      range_meaning() const override
      {
        return "break distance";
      }
    };

    /// Contact history with the bond held at its reference gap: a bonded
    /// pair's unilateral constraint is measured from the bond's smallest gap
    /// instead of from max(0, gap), so it closes back to it. The velocity-
    /// level constraint of a pressed pair that slides lets its gap creep by
    /// ~(h v_t)^2 / (2 d) per step; under contact history that creep breaks
    /// bonds that were never pulled open (at I = 0.01, eta = 10, h = 0.1 t0:
    /// 4 % of the bonded contacts, docs/performance.md). Held, a bond opens
    /// only when it is pulled at the adhesive limit.
    class HeldBond final : public ContactHistory
    {
    public:
      double
      signorini_gap(double gap, double bond_gap, double plain) const override
      {
        // Closing back to the reference (<= 0), never pushed out of a
        // deeper overlap.
        return bond_gap <= 0 ? std::max(gap - bond_gap, 0.0) : plain;
      }
    };
  } // namespace

  const std::vector<AdhesionRuleRow> &
  EnumNames<AdhesionRule>::rows()
  {
    // Local statics: built on first use, whichever static needs them first.
    static const GapTolerance                 gap_tolerance;
    static const ContactHistory               contact_history;
    static const HeldBond                     held_bond;
    static const std::vector<AdhesionRuleRow> table{
      {AdhesionRule::gap_tolerance, "gap tolerance", &gap_tolerance},
      {AdhesionRule::contact_history, "contact history", &contact_history},
      {AdhesionRule::held_bond, "held bond", &held_bond}};
    return table;
  }

  const AdhesionLaw &
  adhesion_law(AdhesionRule rule)
  {
    for (const auto &row : EnumNames<AdhesionRule>::rows())
      if (row.value == rule)
        return *row.law;
    throw std::invalid_argument("adhesion_law: not an AdhesionRule");
  }
} // namespace cohflow::dem
