#include <coupling/rheology_registry.h>

#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

using namespace cohflow::coupling;

namespace
{
  RheologyParameters
  paper_parameters(double adhesion_force = 0)
  {
    RheologyParameters p;
    p.grains.diameter       = 1e-3;
    p.grains.density        = 2500;
    p.grains.adhesion_force = adhesion_force;
    return p;
  }

  // Pressure at which the adhesion index is eta for d = 1 mm, fc = 1 N/m.
  double
  pressure_for_eta(double eta)
  {
    return 1.0 / (eta * 1e-3);
  }
} // namespace

TEST(Rheology, MuOfIHasThePaperLimits)
{
  const auto   law = create_rheology("mu(I)", paper_parameters());
  const double p   = 100;
  // Eq. 6: mu -> mu1 as I -> 0, mu -> mu2 as I -> infinity, mu1+mu2 / 2 at
  // I = I0 (exact algebra, so round-off tolerances).
  EXPECT_NEAR(law->at_inertial_number(0, p).friction, 0.29, 1e-15);
  EXPECT_NEAR(law->at_inertial_number(1e12, p).friction, 0.80, 1e-12);
  EXPECT_NEAR(law->at_inertial_number(0.19, p).friction, 0.545, 1e-15);
  EXPECT_NEAR(law->at_inertial_number(0.19, p).shear_stress, 54.5, 1e-12);
  EXPECT_FALSE(law->cohesive());
}

TEST(Rheology, CohesiveLawWithoutAdhesionIsMuOfI)
{
  const auto plain    = create_rheology("mu(I)", paper_parameters());
  const auto cohesive = create_rheology("cohesive mu(I)", paper_parameters());
  EXPECT_FALSE(cohesive->cohesive());
  for (double I : {0.0, 1e-3, 0.1, 2.0})
    {
      const auto a = plain->at_inertial_number(I, 50);
      const auto b = cohesive->at_inertial_number(I, 50);
      // Effects on demand: the same code path, bit-identical.
      EXPECT_EQ(a.shear_stress, b.shear_stress);
      EXPECT_EQ(a.dtau_dI, b.dtau_dI);
      EXPECT_EQ(b.cohesion, 0.0);
    }
}

TEST(Rheology, CohesiveLawMatchesEquationsFourToEight)
{
  const auto   law = create_rheology("cohesive mu(I)", paper_parameters(1.0));
  const double eta = 10, p = pressure_for_eta(eta), I = 0.05;
  const auto   s  = law->at_inertial_number(I, p);
  const double Ic = I / std::sqrt(1 + 0.08 * eta);
  const double cp = 0.02 * eta / (1 - 6.4 * std::log(1 - Ic));
  const double mu = 0.29 + 0.51 / (1 + 0.19 / I);
  EXPECT_NEAR(s.adhesion_index, eta, 1e-12);
  EXPECT_NEAR(s.cohesive_inertial_number, Ic, 1e-15);
  EXPECT_NEAR(s.cohesion / p, cp, 1e-14);
  EXPECT_NEAR(s.shear_stress / p, mu + cp * std::sqrt(1 - mu * mu), 1e-14);
  // Quasi-static limit: c/(p eta) = k0.
  EXPECT_NEAR(law->at_inertial_number(0, p).cohesion / (p * eta), 0.02, 1e-15);
}

TEST(Rheology, ConstantCohesionAddsC)
{
  auto prm                  = paper_parameters();
  prm.coefficients.cohesion = 30;
  const auto law            = create_rheology("constant cohesion", prm);
  EXPECT_NEAR(law->yield_stress(100), 0.29 * 100 + 30, 1e-12);
  EXPECT_TRUE(law->cohesive());
}

TEST(Rheology, DerivativesMatchFiniteDifferences)
{
  auto prm                  = paper_parameters(1.0);
  prm.coefficients.cohesion = 10;
  const double eps          = 1e-3;
  for (const std::string name :
       {"mu(I)", "constant cohesion", "cohesive mu(I)"})
    for (double p : {20.0, 100.0, 1000.0})
      for (double gd : {1e-3, 0.5, 20.0, 300.0})
        {
          const auto   law    = create_rheology(name, prm);
          const double h      = 1e-4 * gd;
          const auto   v      = law->viscosity(gd, p, eps);
          const double fd_eta = (law->viscosity(gd + h, p, eps).viscosity -
                                 law->viscosity(gd - h, p, eps).viscosity) /
                                (2 * h);
          const double fd_tau = (law->at_shear_rate(gd + h, p).shear_stress -
                                 law->at_shear_rate(gd - h, p).shear_stress) /
                                (2 * h);
          // Central differences with h = 1e-4 gd: truncation O((h/gd)^2)
          // ~ 1e-8 relative; round-off ~ 1e-16 f / h. Allow 1e-6 relative
          // plus ten times the round-off.
          const double tau = law->at_shear_rate(gd, p).shear_stress;
          EXPECT_NEAR(v.dviscosity_drate,
                      fd_eta,
                      1e-6 * std::abs(fd_eta) + 1e-15 * v.viscosity / h)
            << name << " p=" << p << " gd=" << gd;
          EXPECT_NEAR(law->dtau_drate(law->at_shear_rate(gd, p), p),
                      fd_tau,
                      1e-6 * std::abs(fd_tau) + 1e-15 * tau / h)
            << name << " p=" << p << " gd=" << gd;
          EXPECT_NEAR(v.dstress_drate,
                      v.viscosity + gd * v.dviscosity_drate,
                      1e-12 * v.viscosity);
        }
}

TEST(Rheology, RegularizedViscosityIsFiniteAtRestAndTendsToTauOverRate)
{
  const auto   law = create_rheology("mu(I)", paper_parameters());
  const double p = 100, eps = 1e-4;
  const auto   rest = law->viscosity(0, p, eps);
  EXPECT_TRUE(std::isfinite(rest.viscosity));
  // At rest eta = tau(eps)/eps, which is the yield stress over eps up to
  // the O(I(eps)/I0) rise of mu: I(eps) = 1.6e-7 here, so 1e-5 relative.
  EXPECT_NEAR(rest.viscosity,
              law->yield_stress(p) / eps,
              1e-5 * rest.viscosity);
  // Far above eps the regularization is a relative O((eps/gd)^2) change.
  const double gd = 10;
  EXPECT_NEAR(law->viscosity(gd, p, eps).viscosity * gd,
              law->at_shear_rate(gd, p).shear_stress,
              1e-9 * law->at_shear_rate(gd, p).shear_stress);
}

TEST(Rheology, CohesiveInertialNumberNearOneIsClampedAndFinite)
{
  const auto   law = create_rheology("cohesive mu(I)", paper_parameters(1.0));
  const double p   = pressure_for_eta(5);
  for (double I : {1.0, 1.6, 1.67332, 5.0, 1e3})
    {
      const auto s = law->at_inertial_number(I, p);
      EXPECT_TRUE(std::isfinite(s.shear_stress)) << I;
      EXPECT_TRUE(std::isfinite(s.dtau_dI)) << I;
      EXPECT_LE(s.cohesive_inertial_number, 1 - 1e-6);
    }
  // Ic = I/sqrt(1.4) > 1 for I = 5: clamped and reported.
  EXPECT_TRUE(law->at_inertial_number(5.0, p).ic_clamped);
  EXPECT_FALSE(law->at_inertial_number(0.1, p).ic_clamped);
  EXPECT_TRUE(law->check_flow_curve(p, 1e-4, 10.0).ic_clamped);
}

TEST(Rheology, NonMonotoneFlowCurveDetectedAtEta30)
{
  const auto law    = create_rheology("cohesive mu(I)", paper_parameters(1.0));
  const auto strong = law->check_flow_curve_at_adhesion_index(30);
  EXPECT_FALSE(strong.monotone);
  EXPECT_LT(strong.min_slope, 0);
  EXPECT_LT(strong.first_decreasing_I, strong.last_decreasing_I);
  EXPECT_NE(strong.message().find("non-monotone"), std::string::npos);
  // The paper sees a whole-packing shear (monotone within its data) up to
  // eta = 20 over its range of I; eta = 10 is monotone over [1e-5, 1].
  EXPECT_TRUE(law->check_flow_curve_at_adhesion_index(10).monotone);
  EXPECT_TRUE(law->check_flow_curve_at_adhesion_index(10).message().empty());
  EXPECT_TRUE(create_rheology("mu(I)", paper_parameters())
                ->check_flow_curve(100)
                .monotone);
}

namespace
{
  // A flow curve whose slope dtau/dI / p is -1 inside the windows [lo, hi]
  // and +1 elsewhere: where the scan sees it decrease is set by hand.
  class SlopeWindow : public Rheology
  {
  public:
    explicit SlopeWindow(std::vector<std::pair<double, double>> windows)
      : Rheology(paper_parameters().grains)
      , windows(std::move(windows))
    {}
    std::string
    name() const override
    {
      return "slope window";
    }
    bool
    cohesive() const override
    {
      return false;
    }
    const RheologyCoefficients &
    coefficients() const override
    {
      return c;
    }
    StressState
    at_inertial_number(double I, double p) const override
    {
      StressState s;
      s.inertial_number = I;
      s.shear_stress    = p;
      s.dtau_dI         = p;
      for (const auto &[lo, hi] : windows)
        if (I >= lo && I <= hi)
          s.dtau_dI = -p;
      return s;
    }

  private:
    RheologyCoefficients                   c;
    std::vector<std::pair<double, double>> windows;
  };
} // namespace

TEST(Rheology, FlowCurveDecreasingAtOneScanPointOnlyIsNotNonMonotone)
{
  // Scan points 1e-2, 10^-1.5, 0.1, 10^-0.5, 1 (n = 5). A decrease is
  // reported only over a nonzero range of I (two consecutive decreasing
  // points); a single point, the end point or an interior one, is not an
  // interval ("I in [1, 1]").
  const auto scan = [](std::vector<std::pair<double, double>> windows) {
    return SlopeWindow(std::move(windows)).check_flow_curve(100, 1e-2, 1, 5);
  };
  const auto end_point = scan({{0.5, 2}});
  EXPECT_TRUE(end_point.monotone);
  EXPECT_TRUE(end_point.message().empty()) << end_point.message();
  EXPECT_EQ(end_point.min_slope, -1); // still seen
  const auto interior = scan({{0.05, 0.2}});
  EXPECT_TRUE(interior.monotone) << interior.message();
  // Two points: the interval between them, [10^-0.5, 1].
  const auto two = scan({{0.2, 2}});
  EXPECT_FALSE(two.monotone);
  EXPECT_NEAR(two.first_decreasing_I, std::pow(10, -0.5), 1e-12);
  EXPECT_NEAR(two.last_decreasing_I, 1, 1e-12);
  EXPECT_NE(two.message().find("non-monotone"), std::string::npos);
  // Two separate single points (1e-2 and 0.1) make no interval either.
  EXPECT_TRUE(scan({{0.005, 0.02}, {0.05, 0.2}}).monotone);
  const auto middle = scan({{0.02, 0.2}}); // 10^-1.5 and 0.1
  EXPECT_FALSE(middle.monotone);
  EXPECT_NEAR(middle.first_decreasing_I, std::pow(10, -1.5), 1e-12);
  EXPECT_NEAR(middle.last_decreasing_I, 0.1, 1e-12);
}

TEST(RheologyRegistry, LooksUpByNameAndRefusesUnknownNames)
{
  const auto names = rheology_names();
  ASSERT_GE(names.size(), 3u);
  EXPECT_EQ(names[0], "mu(I)");
  EXPECT_EQ(create_rheology("cohesive mu(I)", paper_parameters())->name(),
            "cohesive mu(I)");
  EXPECT_EQ(create_rheology("constant cohesion", paper_parameters())->name(),
            "constant cohesion");
  try
    {
      create_rheology("Bingham", paper_parameters());
      FAIL() << "an unknown name must throw";
    }
  catch (const UnknownRheology &e)
    {
      EXPECT_NE(std::string(e.what()).find("cohesive mu(I)"),
                std::string::npos);
    }
  EXPECT_FALSE(rheology_description("mu(I)").empty());
}

TEST(RheologyRegistry, RefusesUnphysicalCoefficients)
{
  auto prm             = paper_parameters();
  prm.coefficients.mu2 = 0.2; // below mu1
  EXPECT_THROW(create_rheology("mu(I)", prm), std::invalid_argument);
  prm                 = paper_parameters();
  prm.grains.diameter = -1;
  EXPECT_THROW(create_rheology("mu(I)", prm), std::invalid_argument);
}

TEST(Rheology, RefusesNonPositivePressure)
{
  const auto law = create_rheology("mu(I)", paper_parameters());
  EXPECT_THROW(law->at_inertial_number(0.1, 0.0), std::domain_error);
  EXPECT_THROW(law->at_inertial_number(0.1, std::nan("")), std::domain_error);
}
