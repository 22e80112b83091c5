// The "DEM table" law in the continuum solver: the default cohesive plane
// solved with a table generated from the closed-form law it is compared to.
#include <coupling/rheology_tabulated.h>

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "flow_cases.h"

using namespace cohflow;

TEST(FlowTable, TableOfTheClosedFormGivesTheClosedFormProfile)
{
  const auto c      = cohflow::testing::cohesive_plane_case(1.0);
  const auto closed = c.run();
  ASSERT_TRUE(closed.converged) << closed.diagnosis;

  // The grid of data/rheology/closed_form_paper.h5 (`cohflow table
  // closed-form`); outside it (the plug: I < 1e-3 or eta > 20) the
  // table's closed form, which is here the exact law.
  const auto                        I   = coupling::spaced(1e-3, 0.5, 17, true);
  const auto                        eta = coupling::spaced(0, 20, 11, false);
  const coupling::TabulatedRheology law(
    c.rheology.grains,
    coupling::closed_form_table({}, I, eta, 0.01),
    coupling::OutOfRangePolicy::closed_form,
    "closed-form test table");
  continuum::FlowSolver     solver(c.problem, law);
  continuum::OutputSettings output;
  output.quiet       = true;
  output.write_files = false;
  const auto table   = solver.run(output);
  ASSERT_TRUE(table.converged) << table.diagnosis;
  EXPECT_EQ(table.rheology, "DEM table");

  // Interpolation error of q/p inside the table (sampled, the sheared
  // layer's eta range 1.9-9.7 included).
  double dq = 0;
  for (double e : coupling::spaced(1, 12, 45, false))
    for (double i : coupling::spaced(1e-3, 0.3, 120, true))
      {
        const double p = 1.0 / (e * 1e-3);
        const double exact =
          coupling::create_rheology("cohesive mu(I)", c.rheology)
            ->at_inertial_number(i, p)
            .shear_stress /
          p;
        dq = std::max(dq, std::abs(law.sample(i, e).q_over_p - exact));
      }
  // The same mesh: compare the profiles point by point.
  ASSERT_EQ(table.profile.size(), closed.profile.size());
  double du = 0;
  for (std::size_t k = 0; k < table.profile.size(); ++k)
    du = std::max(du, std::abs(table.profile[k].u - closed.profile[k].u));
  du /= closed.surface_velocity;
  const auto coverage = law.coverage();
  std::cout << "max |dq/p| " << dq << ", max |du|/u_s " << du << ", surface "
            << table.surface_velocity << " vs " << closed.surface_velocity
            << ", plug " << table.plug_thickness << " vs "
            << closed.plug_thickness << "\n"
            << coverage.to_text();
  EXPECT_LT(dq, 1e-3);
  // A q/p error dq moves I by dI/I = dq / (d(q/p)/d ln I); over the
  // sheared layer (I ~ 0.01-0.08) d(q/p)/d ln I ~ 0.02-0.08, so u, an
  // integral of I, moves by ~10-50 dq relative at most; measured: 2.2e-4 in
  // q/p, 7.4e-4 in u/u_s (3.3 dq: the errors of the cubic alternate in
  // sign between nodes and partly cancel in the integral).
  EXPECT_LT(du, 10 * dq);
  EXPECT_NEAR(table.plug_thickness,
              closed.plug_thickness,
              0.02 * closed.plug_thickness);

  // Coverage: the solver's queries only (the reference and the checks are
  // uncounted); the plug is outside (I < 1e-3, or eta > 20 near the
  // surface), the sheared layer inside; the stated 1 % error is reported
  // (at most 1 %, less between nodes).
  EXPECT_TRUE(coverage.tracked);
  EXPECT_GT(coverage.n_queries, 0u);
  EXPECT_GT(coverage.fraction_inside(), 0.2);
  EXPECT_LT(coverage.fraction_inside(), 1.0);
  EXPECT_GT(coverage.n_below_I + coverage.n_above_eta, 0u);
  EXPECT_LE(coverage.max_relative_error, 0.01 + 1e-12);
  EXPECT_GT(coverage.max_relative_error, 0.005);
  EXPECT_GT(coverage.mean_relative_error(), 0.005);
}
