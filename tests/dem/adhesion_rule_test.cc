#include <dem/adhesion_rule.h>

#include <gtest/gtest.h>

#include <string>

using namespace cohflow::dem;

TEST(AdhesionRule, TheTableNamesEveryRuleAndGivesTheParameterOptions)
{
  EXPECT_EQ(names_of<AdhesionRule>("|"),
            "gap tolerance|contact history|held bond");
  for (const auto &row : EnumNames<AdhesionRule>::rows())
    {
      EXPECT_EQ(value_named<AdhesionRule>(row.name), row.value);
      EXPECT_EQ(&adhesion_law(row.value), row.law);
    }
  try
    {
      value_named<AdhesionRule>("capillary bridge");
      FAIL() << "no exception";
    }
  catch (const std::invalid_argument &e)
    {
      EXPECT_EQ(std::string(e.what()),
                "unknown adhesion rule \"capillary bridge\" (gap tolerance | "
                "contact history | held bond)");
    }
}

TEST(AdhesionRule, CheckpointCodesNeverChange)
{
  // Engine checkpoints (v4 on) store the enumerator's value.
  EXPECT_EQ(static_cast<unsigned int>(AdhesionRule::gap_tolerance), 0u);
  EXPECT_EQ(static_cast<unsigned int>(AdhesionRule::contact_history), 1u);
  EXPECT_EQ(static_cast<unsigned int>(AdhesionRule::held_bond), 2u);
  EXPECT_FALSE(is_named(static_cast<AdhesionRule>(3)));
  EXPECT_THROW(adhesion_law(static_cast<AdhesionRule>(3)),
               std::invalid_argument);
}

TEST(AdhesionRule, OnlyTheGapToleranceCapturesAnOpenPair)
{
  const double range = 1e-4, open = 0.5 * range;
  EXPECT_TRUE(
    adhesion_law(AdhesionRule::gap_tolerance).pulls(open, unbonded, range));
  for (const auto rule :
       {AdhesionRule::contact_history, AdhesionRule::held_bond})
    {
      SCOPED_TRACE(name_of(rule));
      const auto &law = adhesion_law(rule);
      EXPECT_FALSE(law.pulls(open, unbonded, range));
      EXPECT_TRUE(law.pulls(0.0, unbonded, range)); // a touch bonds
      // Bonded at an overlap of 1e-3: pulls up to the break distance from it.
      EXPECT_TRUE(law.pulls(-1e-3 + range, -1e-3, range));
      EXPECT_FALSE(law.pulls(-1e-3 + 2 * range, -1e-3, range));
      EXPECT_FALSE(law.pulls(-1.0, broken_bond, range));
    }
}

TEST(AdhesionRule, BondsFollowTheContactHistory)
{
  for (const auto rule :
       {AdhesionRule::contact_history, AdhesionRule::held_bond})
    {
      SCOPED_TRACE(name_of(rule));
      const auto &law = adhesion_law(rule);
      // Held (pressed or pulling): the smallest gap, never above 0.
      EXPECT_EQ(law.bond_after_step(unbonded, -2e-3, true), -2e-3);
      EXPECT_EQ(law.bond_after_step(-2e-3, -1e-3, true), -2e-3);
      EXPECT_EQ(law.bond_after_step(unbonded, 1e-5, true), 0.0);
      EXPECT_EQ(law.bond_after_step(broken_bond, -1e-3, true), -1e-3);
      // Let go: inside the overlap the bond is broken, outside it is gone.
      EXPECT_EQ(law.bond_after_step(-2e-3, -1e-3, false), broken_bond);
      EXPECT_EQ(law.bond_after_step(-2e-3, 1e-3, false), unbonded);
    }
  // Without memory a pair stays unbonded.
  EXPECT_EQ(adhesion_law(AdhesionRule::gap_tolerance)
              .bond_after_step(unbonded, -1e-3, true),
            unbonded);
}

TEST(AdhesionRule, OnlyAHeldBondClosesBackToItsReferenceGap)
{
  // A pulling pair at gap -1e-4 bonded at -3e-4; 'plain' is what any other
  // pair may close (its overlap stays: 0 without recovery).
  const double gap = -1e-4, bond_gap = -3e-4, plain = 0.0;
  EXPECT_EQ(
    adhesion_law(AdhesionRule::held_bond).signorini_gap(gap, bond_gap, plain),
    gap - bond_gap);
  EXPECT_EQ(
    adhesion_law(AdhesionRule::held_bond).signorini_gap(-5e-4, bond_gap, plain),
    0.0); // never pushed out of a deeper overlap
  for (const auto rule :
       {AdhesionRule::gap_tolerance, AdhesionRule::contact_history})
    EXPECT_EQ(adhesion_law(rule).signorini_gap(gap, bond_gap, plain), plain);
}
