// Coarse graining into profiles: the kernels, the fields of synthetic
// snapshots whose profiles are known exactly, the momentum balance of piles
// settled by the real engine, the blocked errors and the checkpoint.
//
// Synthetic media are rows of disks at spacing s. A row sum s sum_k phi(y -
// k s) differs from the integral of phi by the rectangle rule's error; with
// the points of evaluation midway between rows, the rows lie symmetrically
// about every point, which makes the kernel's first moment over them vanish
// exactly, and with 6 w (the cut Gaussian's support) a multiple of s the
// kernel's jumps at +-3w cancel: what is left is the error of its kinks
// there, s^2 |B_2(1/2)| / 2 = s^2 / 24 per unit change of slope (B_n the
// Bernoulli polynomials), and for Lucy that of its jumps in phi''' (180 /
// c^4 in all), s^4 |B_4(1/2)| / 24 = 1.2e-3 s^4 per unit. These set the
// tolerances below.

#include <coupling/coarse_graining.h>
#include <coupling/shear_run.h>
#include <dem/contact_dynamics.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <tuple>

using namespace cohflow;
using coupling::CoarseGrainedFields;
using coupling::CoarseGrainingKernel;
using coupling::CoarseGrainingSettings;
using coupling::Kernel;
using coupling::ProfileAverager;

namespace
{
  constexpr double pi = 3.14159265358979323846;

  double
  uniform(std::mt19937_64 &rng)
  {
    return (rng() >> 11) * 0x1.0p-53;
  }

  /// Rows of @p per_row equal disks (radius @p r, touching in x when r =
  /// width / (2 per_row)) at heights y0 + k s, k = 0..n_rows-1, at rest.
  dem::Snapshot
  rows_of_disks(double width,
                int    per_row,
                double r,
                double y0,
                double s,
                int    n_rows)
  {
    dem::Snapshot snapshot;
    snapshot.cell_width = width;
    for (int k = 0; k < n_rows; ++k)
      for (int c = 0; c < per_row; ++c)
        {
          snapshot.position.emplace_back((c + 0.5) * width / per_row,
                                         y0 + k * s);
          snapshot.velocity.emplace_back(0, 0);
          snapshot.radius.push_back(r);
          snapshot.omega.push_back(0);
          snapshot.is_wall.push_back(false);
        }
    return snapshot;
  }

  CoarseGrainingSettings
  settings_for(CoarseGrainingKernel kernel,
               double               width,
               double               y_min,
               double               y_max,
               std::size_t          n_points)
  {
    CoarseGrainingSettings s;
    s.kernel   = kernel;
    s.width    = width;
    s.y_min    = y_min;
    s.y_max    = y_max;
    s.n_points = n_points;
    return s;
  }

  /// The trapezoid rule over the evaluation points.
  double
  integral(const std::vector<double> &y, const std::vector<double> &f)
  {
    double sum = 0;
    for (std::size_t k = 1; k < y.size(); ++k)
      sum += 0.5 * (f[k] + f[k - 1]) * (y[k] - y[k - 1]);
    return sum;
  }

  coupling::CoarseGrainedProfile
  profile_of(const dem::Snapshot &snapshot, const CoarseGrainingSettings &s)
  {
    return coupling::derive_profile(coupling::coarse_grain(snapshot, s), s);
  }

  const std::vector<double> &
  values(const coupling::CoarseGrainedProfile &p, const std::string &name)
  {
    return p.column(name).value;
  }

  /// The two kernels at the widths of the row tests: the cut Gaussian with
  /// 6 w = 12 s, Lucy with c = 6 s.
  const std::vector<std::pair<CoarseGrainingKernel, double>> &
  row_kernels()
  {
    static const std::vector<std::pair<CoarseGrainingKernel, double>> k = {
      {CoarseGrainingKernel::gaussian, 2.0}, {CoarseGrainingKernel::lucy, 6.0}};
    return k;
  }
} // namespace

TEST(CoarseGraining, KernelsHaveUnitMassAndTheStatedVariance)
{
  for (const auto type :
       {CoarseGrainingKernel::gaussian, CoarseGrainingKernel::lucy})
    {
      SCOPED_TRACE(dem::name_of(type));
      const Kernel phi(type, 0.7);
      EXPECT_EQ(phi.cumulative(-phi.reach()), 0.0);
      EXPECT_EQ(phi.cumulative(phi.reach()), 1.0);
      EXPECT_EQ(phi(phi.reach()), 0.0);
      EXPECT_DOUBLE_EQ(phi.cumulative(0), 0.5);
      // Midpoint rule on 2e5 cells: the cut Gaussian's jumps at +-reach
      // fall on cell edges, its kinks and Lucy's third-derivative jumps
      // leave < 1e-10.
      const int    n    = 200000;
      const double h    = 2 * phi.reach() / n;
      double       mass = 0, second = 0;
      for (int k = 0; k < n; ++k)
        {
          const double x = -phi.reach() + (k + 0.5) * h;
          mass += phi(x) * h;
          second += x * x * phi(x) * h;
        }
      EXPECT_NEAR(mass, 1.0, 1e-10);
      EXPECT_NEAR(second, phi.variance(), 1e-10);
      // cumulative() is the integral of phi: central differences at h =
      // 1e-5 err by h^2 |phi''| / 6 < 1e-9 (Lucy's |phi''(0)| = 15 / c^3 =
      // 44) plus 1e-11 of rounding.
      const double h_fd = 1e-5;
      for (const double x : {-1.9, -0.8, -0.1, 0.05, 0.3, 1.2})
        EXPECT_NEAR((phi.cumulative(x + h_fd) - phi.cumulative(x - h_fd)) /
                      (2 * h_fd),
                    phi(x),
                    1e-8)
          << x;
      // On both sides of 1e-5 w, where the segment mean switches to the
      // point value, it is the midpoint value up to 1e-10 of phi(0).
      for (const double a : {-0.9, 0.0, 0.4})
        {
          for (const double length : {0.99e-5 * 0.7, 1.01e-5 * 0.7})
            EXPECT_NEAR(phi.segment_mean(a, a + length),
                        phi(a + 0.5 * length),
                        1e-10 * phi(0))
              << a << " " << length;
          EXPECT_NEAR(phi.segment_mean(a, a + 0.3),
                      phi.segment_mean(a + 0.3, a),
                      1e-15);
        }
    }
  // The cut removes 2.7 % of the Gaussian's variance.
  EXPECT_NEAR(Kernel(CoarseGrainingKernel::gaussian, 1).variance(),
              0.973337,
              1e-6);
}

TEST(CoarseGraining, UniformArrayHasItsAreaFraction)
{
  // A square array of touching disks (s = 1, r = 1/2): nu = pi/4. Points
  // midway between rows, far (> 20) from the ends of the array. The cut
  // Gaussian (w = 2 s) errs by its two kinks, 2 |phi'(3w)| s^2 / 24 =
  // 2.8e-4 relative (measured 2.7e-4); Lucy (c = 6 s) by 1.2e-3 (s/c)^4
  // 180 = 1.7e-4 (measured 1.7e-4). A Gaussian not renormalised after the
  // cut would be 2.7e-3 low.
  const auto snapshot = rows_of_disks(10, 10, 0.5, 0, 1, 61);
  for (const auto &[kernel, width] : row_kernels())
    {
      SCOPED_TRACE(dem::name_of(kernel));
      const auto   s  = settings_for(kernel, width, 20.5, 39.5, 20);
      const auto   p  = profile_of(snapshot, s);
      const auto  &nu = values(p, "solid_fraction");
      const double tolerance =
        kernel == CoarseGrainingKernel::gaussian ? 3e-4 : 2e-4;
      for (std::size_t k = 0; k < p.y.size(); ++k)
        EXPECT_NEAR(nu[k] / (pi / 4), 1.0, tolerance) << p.y[k];
      // The mass density is the solid fraction times the grain density.
      EXPECT_DOUBLE_EQ(values(p, "mass_density")[7], s.density * nu[7]);
    }
}

TEST(CoarseGraining, MassIsConserved)
{
  // 400 disks at random heights in [10, 30], the points covering [0, 40]
  // at spacing 0.01: every kernel lies inside, so the trapezoid rule of rho
  // is the total mass over L up to the rule's error. For the cut Gaussian
  // (w = 1) the jumps cancel (6 w is a multiple of the spacing) and the
  // kinks leave 2 |phi'(3w)| dy^2/12 = 2.2e-7 relative at most; Lucy (c =
  // 2) leaves (dy/c)^4 / 4 = 2e-10.
  std::mt19937_64 rng(11);
  dem::Snapshot   snapshot;
  snapshot.cell_width = 7;
  double mass         = 0;
  for (int i = 0; i < 400; ++i)
    {
      const double r = 0.3 + 0.4 * uniform(rng);
      snapshot.position.emplace_back(7 * uniform(rng), 10 + 20 * uniform(rng));
      snapshot.velocity.emplace_back(0, 0);
      snapshot.radius.push_back(r);
      snapshot.omega.push_back(0);
      snapshot.is_wall.push_back(false);
      mass += 2.5 * pi * r * r;
    }
  for (const auto &[kernel, width, tolerance] :
       {std::tuple{CoarseGrainingKernel::gaussian, 1.0, 2.5e-7},
        std::tuple{CoarseGrainingKernel::lucy, 2.0, 1e-9}})
    {
      SCOPED_TRACE(dem::name_of(kernel));
      auto s       = settings_for(kernel, width, 0, 40, 4001);
      s.density    = 2.5;
      const auto p = profile_of(snapshot, s);
      EXPECT_NEAR(integral(p.y, values(p, "mass_density")) /
                    (mass / snapshot.cell_width),
                  1.0,
                  tolerance);
    }
}

namespace
{
  /// Rows at spacing s = 1/4 (40 touching disks of radius 1/8 in L = 10)
  /// from y = -30 to 30, with v_x = field(y) for each disk.
  dem::Snapshot
  moving_rows(const std::function<double(double)> &field)
  {
    auto snapshot = rows_of_disks(10, 40, 0.125, -30, 0.25, 241);
    for (std::size_t i = 0; i < snapshot.n_disks(); ++i)
      snapshot.velocity[i].x() = field(snapshot.position[i].y());
    return snapshot;
  }
} // namespace

TEST(CoarseGraining, LinearVelocityIsRecoveredWithoutKineticStress)
{
  // Midway between rows the rows are symmetric about each point, so the
  // kernel-weighted mean of a linear field is its value there: exact up
  // to rounding (sums of ~2000 terms: 1e-12). So it is at each disk's own
  // row (u(y_i) for v'), which leaves no velocity fluctuation and no
  // kinetic stress.
  const double a = 0.3, u0 = 1.5;
  const auto   snapshot = moving_rows([&](double y) { return u0 + a * y; });
  for (const auto &[kernel, width] : row_kernels())
    {
      SCOPED_TRACE(dem::name_of(kernel));
      const auto   s   = settings_for(kernel, width, -9.875, 9.875, 80);
      const auto   p   = profile_of(snapshot, s);
      const double rho = values(p, "mass_density")[40];
      for (std::size_t k = 0; k < p.y.size(); ++k)
        {
          EXPECT_NEAR(values(p, "u_x")[k], u0 + a * p.y[k], 1e-12) << p.y[k];
          EXPECT_EQ(values(p, "u_y")[k], 0.0);
          EXPECT_NEAR(values(p, "shear_rate")[k], a, 1e-11) << p.y[k];
          for (const char *name : {"sigma_k_xx", "sigma_k_yy", "sigma_k_xy"})
            EXPECT_NEAR(values(p, name)[k], 0.0, 1e-24 * rho) << name;
        }
    }
}

TEST(CoarseGraining, ParabolicVelocityHasTheKernelsSmoothingBias)
{
  // u_x = b y^2 smoothed: b (y^2 + m2) with m2 the kernel's second moment
  // over the rows (symmetric about each point midway between rows), which
  // is its variance (0.97334 w^2 for the cut Gaussian, 2 c^2/21 for Lucy)
  // up to the row sums' error: for the Gaussian the kinks of x^2 phi at
  // +-3w, 21 w phi(3w) each, give 2 * 21 w phi(3w) s^2 / 24 = 4.9e-4
  // (measured 4.2e-4); Lucy's is O(s^4) (measured 6e-6). With w^2 instead
  // of the cut Gaussian's variance the bias would be 0.11 off. The central
  // differences of a parabola are exact: the shear rate is 2 b y inside,
  // off by b dy at the one-sided ends.
  const double b        = 0.2;
  const auto   snapshot = moving_rows([&](double y) { return b * y * y; });
  for (const auto &[kernel, width] : row_kernels())
    {
      SCOPED_TRACE(dem::name_of(kernel));
      const auto   s  = settings_for(kernel, width, -9.875, 9.875, 80);
      const auto   p  = profile_of(snapshot, s);
      const double m2 = Kernel(kernel, width).variance();
      const double tolerance =
        kernel == CoarseGrainingKernel::gaussian ? 6e-4 : 2e-5;
      const double dy = p.y[1] - p.y[0];
      const auto  &u  = values(p, "u_x");
      const auto  &gd = values(p, "shear_rate");
      for (std::size_t k = 0; k < p.y.size(); ++k)
        {
          const double y = p.y[k];
          EXPECT_NEAR(u[k] - b * y * y, b * m2, b * tolerance) << y;
          const bool   end      = k == 0 || k + 1 == p.y.size();
          const double expected = 2 * b * y + (k == 0 ? b * dy : 0) -
                                  (k + 1 == p.y.size() ? b * dy : 0);
          EXPECT_NEAR(gd[k], expected, 1e-10) << y << (end ? " (end)" : "");
        }
    }
}

TEST(CoarseGraining, KineticStressRecoversTheVelocityVariance)
{
  // A square array (s = 1, 20 disks a row) in a shear flow v_x = a y plus
  // independent fluctuations d of variance sigma^2 in x and y (uniform,
  // so <d^4> = 1.8 sigma^4), 100 snapshots: sigma_k_xx = sigma_k_yy = rho
  // sigma^2 (1 - e). The bias e comes from u(y_i) of the same snapshot,
  // which holds d_i with the weight W_ii = phi(0) s / 20 = 1 % and the
  // others' with sum W^2 = 1/N_eff = 0.7 % (N_eff = 20 * 2 sqrt(pi) w / s
  // = 142): <v'^2> = sigma^2 (1 - 2 W_ii + 1/N_eff), e = 1.3 %. The mean
  // over 100 snapshots scatters by sqrt(0.8 / (N_eff 100)) = 0.75 % at a
  // point, sigma_k_xy by sqrt(1 / (N_eff 100)) = 0.84 % of rho sigma^2: 5 %
  // covers the bias and 4.5 standard deviations.
  const double a = 0.3, sigma = 0.1;
  auto         snapshot = rows_of_disks(20, 20, 0.5, 0, 1, 61);
  auto s = settings_for(CoarseGrainingKernel::gaussian, 2, 20.5, 39.5, 20);
  ProfileAverager averager(s);
  std::mt19937_64 rng(3);
  const auto      noise = [&] {
    return sigma * std::sqrt(3.0) * (2 * uniform(rng) - 1);
  };
  for (int t = 0; t < 100; ++t)
    {
      for (std::size_t i = 0; i < snapshot.n_disks(); ++i)
        snapshot.velocity[i] = {a * snapshot.position[i].y() + noise(),
                                noise()};
      averager.add(snapshot);
    }
  const auto p = averager.profile();
  for (std::size_t k = 0; k < p.y.size(); ++k)
    {
      const double reference = values(p, "mass_density")[k] * sigma * sigma;
      EXPECT_NEAR(values(p, "sigma_k_xx")[k] / reference, 1.0, 0.05) << p.y[k];
      EXPECT_NEAR(values(p, "sigma_k_yy")[k] / reference, 1.0, 0.05) << p.y[k];
      EXPECT_NEAR(values(p, "sigma_k_xy")[k] / reference, 0.0, 0.04) << p.y[k];
      // Without contacts the kinetic stress is all the stress.
      EXPECT_EQ(values(p, "sigma_yy")[k], values(p, "sigma_k_yy")[k]);
    }
}

namespace
{
  void
  add_disk(dem::Snapshot &s, const Eigen::Vector2d &x, double r, bool wall)
  {
    s.position.push_back(x);
    s.velocity.emplace_back(0, 0);
    s.radius.push_back(r);
    s.omega.push_back(0);
    s.is_wall.push_back(wall);
  }

  /// A contact from disk i to disk j of @p s along their centres (branch
  /// @p branch, so that periodic images can be given explicitly).
  void
  add_contact(dem::Snapshot         &s,
              std::size_t            i,
              std::size_t            j,
              const Eigen::Vector2d &branch,
              double                 f_n,
              double                 f_t)
  {
    dem::ContactRecord c;
    c.i      = i;
    c.j      = j;
    c.branch = branch;
    c.normal = branch.normalized();
    c.f_n    = f_n;
    c.f_t    = f_t;
    s.contacts.push_back(c);
  }
} // namespace

TEST(CoarseGraining, LineIntegralConservesTheContactStress)
{
  // One inclined contact across the periodic boundary: the integral over
  // y of sigma_c(a, b) is l_a f_b / L, whatever the kernel, because the
  // segment mean of phi integrates to 1. Trapezoid rule at dy = 1e-3: the
  // Gaussian's kinks (4, each J / l_y in slope, J = phi(3w)) leave
  // 4 J / l_y dy^2 / 12 = 3.7e-9 relative, Lucy far less.
  dem::Snapshot s;
  s.cell_width = 4;
  add_disk(s, {3.8, 10.0}, 0.5, false);
  add_disk(s, {0.4, 10.8}, 0.5, false);
  const Eigen::Vector2d l(0.6, 0.8);
  add_contact(s, 0, 1, l, 2.0, 0.5);
  const Eigen::Vector2d f = s.contacts[0].force();
  for (const auto &[kernel, width] :
       {std::pair{CoarseGrainingKernel::gaussian, 0.5},
        std::pair{CoarseGrainingKernel::lucy, 1.0}})
    {
      SCOPED_TRACE(dem::name_of(kernel));
      const auto s_cg   = settings_for(kernel, width, 5, 16, 11001);
      const auto fields = coupling::coarse_grain(s, s_cg);
      const auto y      = s_cg.points();
      using F           = CoarseGrainedFields;
      const F::Field component[2][2] = {{F::contact_xx, F::contact_xy},
                                        {F::contact_yx, F::contact_yy}};
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b)
          EXPECT_NEAR(integral(y, fields[component[a][b]]),
                      l[a] * f[b] / s.cell_width,
                      1e-8 * f.norm())
            << a << b;
      // The profile's sigma_c_xy is the symmetric part.
      const auto p = coupling::derive_profile(fields, s_cg);
      EXPECT_NEAR(integral(y, values(p, "sigma_c_xy")),
                  0.5 * (l.x() * f.y() + l.y() * f.x()) / s.cell_width,
                  1e-8 * f.norm());
    }
}

TEST(CoarseGraining, ColumnUnderKnownForcesHasTheExactStressBetweenCentres)
{
  // A column of 8 unit disks on a wall disk (level 0); the contact above
  // level k carries F_k = 8 - k, i -> j alternately upwards and downwards
  // (the stress must not depend on which end is i). A wall-wall contact
  // with a huge force must not count. With kernels narrower than 0.3,
  // points 0.3 or more from every centre see one contact's whole line
  // integral: sigma_yy = F_k / L exactly; at a centre, K(0) = 1/2 makes it
  // the mean of the two contacts there.
  dem::Snapshot s;
  s.cell_width = 1.5;
  add_disk(s, {0.5, 0.5}, 0.5, true); // level 0
  add_disk(s, {-0.5, 0.5}, 0.5, true);
  add_contact(s, 1, 0, {1.0, 0.0}, 1e6, 0);
  const int n = 8;
  for (int k = 1; k <= n; ++k)
    add_disk(s, {0.5, 0.5 + k}, 0.5, false); // level k: disk k + 1
  const auto force = [&](int k) { return k >= 0 && k < n ? n - k : 0.0; };
  for (int k = 0; k < n; ++k)
    {
      const std::size_t lower = k == 0 ? 0 : k + 1, upper = k + 2;
      if (k % 2 == 0)
        add_contact(s, lower, upper, {0, 1}, force(k), 0);
      else
        add_contact(s, upper, lower, {0, -1}, force(k), 0);
    }
  for (const auto &[kernel, width] :
       {std::pair{CoarseGrainingKernel::gaussian, 0.05},
        std::pair{CoarseGrainingKernel::lucy, 0.2}})
    {
      SCOPED_TRACE(dem::name_of(kernel));
      // Points every 0.1 from level 0 to level 8.
      const auto s_cg = settings_for(kernel, width, 0.5, 8.5, 81);
      const auto p    = profile_of(s, s_cg);
      for (std::size_t k = 0; k < p.y.size(); ++k)
        {
          const int level = k / 10, tenths = k % 10;
          if (tenths != 0 && (tenths < 3 || tenths > 7))
            continue; // within the kernel of a centre
          const double expected =
            (tenths == 0 ? 0.5 * (force(level) + force(level - 1)) :
                           force(level)) /
            s.cell_width;
          EXPECT_NEAR(values(p, "sigma_yy")[k], expected, 1e-13 * n) << p.y[k];
          EXPECT_EQ(values(p, "sigma_xx")[k], 0.0) << p.y[k];
          EXPECT_EQ(values(p, "sigma_xy")[k], 0.0) << p.y[k];
        }
      // The wall disks carry no mass: at their centre no grain is in reach.
      EXPECT_EQ(values(p, "solid_fraction")[0], 0.0);
      EXPECT_EQ(values(p, "mass_density")[0], 0.0);
    }
}

namespace
{
  /// A periodic pile of 200 disks, diameters uniform in [2/3, 4/3] (mean
  /// 1, size ratio 2), friction 0.4, on a base of 12 touching fixed disks
  /// of diameter 1 centred on y = 0: one cluster with its three dofs
  /// imposed, as the shear cell's walls. Dropped from a loose lattice.
  struct Pile
  {
    static constexpr double width = 12;
    dem::ContactDynamics    engine;

    Pile()
      : engine(solver_settings())
    {
      std::mt19937_64 rng(5);
      const int       per_row = 8;
      for (int i = 0; i < 200; ++i)
        {
          const double d = (2 + 2 * uniform(rng)) / 3;
          const double x =
            (i % per_row + 0.5 + 0.03 * (uniform(rng) - 0.5)) * width / per_row;
          engine.add_disk({x, 1.2 + 1.4 * (i / per_row)}, d / 2, 1.0);
        }
      std::vector<Eigen::Vector2d> offsets;
      for (int k = 0; k < 12; ++k)
        offsets.emplace_back(k + 0.5 - 0.5 * width, 0.0);
      const auto base = engine.add_cluster(
        {0.5 * width, 0.0}, offsets, std::vector<double>(12, 0.5), 1, 1);
      for (const auto dof : {dem::Dof::x, dem::Dof::y, dem::Dof::rotation})
        engine.impose_velocity(base, dof, 0.0);
    }

    static dem::SolverSettings
    solver_settings()
    {
      dem::SolverSettings s;
      s.time_step      = 5e-3;
      s.friction       = 0.4;
      s.periodic_width = width;
      return s;
    }

    double
    grain_mass() const
    {
      double m = 0;
      for (std::size_t b = 0; b < 200; ++b)
        m += engine.mass(b);
      return m;
    }

    /// Under gravity @p g at the NLGS tolerance 1e-4 until the kinetic
    /// energy per mass is below 1e-10 (grains at ~1e-5), then 100 steps at
    /// 1e-8 (that loose tolerance leaves a creep of ~3e-4 g: a step's
    /// forces are off by the tolerance, and the pile accelerates by that).
    void
    settle(const Eigen::Vector2d &g)
    {
      engine.enable_gravity(g);
      auto &s            = engine.settings();
      s.tolerance        = 1e-4;
      s.max_sweeps       = 5000;
      const double start = engine.time();
      while (engine.time() < start + 2 ||
             engine.kinetic_energy() > 1e-10 * grain_mass())
        {
          engine.step();
          ASSERT_LT(engine.time(), start + 60) << "the pile does not settle";
        }
      s.tolerance  = 1e-8;
      s.max_sweeps = 100000;
      for (int k = 0; k < 100; ++k)
        engine.step();
    }
  };

  /// What the momentum balance of a static pile is checked with, over a
  /// series of steps.
  struct PileBalance
  {
    coupling::CoarseGrainedProfile profile;
    CoarseGrainedFields            mean;
    /// W(y) = (1/L) sum_k m_k (1 - K(y - y_k)): the mass per length above
    /// y, exact for the kernel (mean over the steps).
    std::vector<double> weight_above;
    /// What the exact balance sigma(y, b) = -g_b W(y) + (1/L) d/dt
    /// (momentum above y) + momentum flux leaves: the mean momentum
    /// change (1/(L T)) sum_k m_k |v_k(end) - v_k(start)| and the kinetic
    /// stress, at most 2 E phi(0) / L.
    double inertia = 0;
    /// A bound on the antisymmetric part A = sigma_xy - sigma_yx: torque
    /// balance (sum_c r_k f_t = 0 for each grain k) makes A(y) = (1/L)
    /// sum_c f_t [r_i (seg_c(y) - phi(y - y_i)) + r_j (seg_c(y) - phi(y -
    /// y_j))], seg_c the contact's segment mean; |A| is below the sum of
    /// the absolute values (mean over the steps).
    std::vector<double> antisymmetric_bound;
  };

  PileBalance
  measure(Pile &pile, const CoarseGrainingSettings &s, int n_steps)
  {
    const double L = Pile::width;
    const Kernel phi(s.kernel, s.width);
    const auto   y = s.points();
    PileBalance  balance;
    balance.weight_above.assign(y.size(), 0.0);
    balance.antisymmetric_bound.assign(y.size(), 0.0);
    ProfileAverager averager(s);
    const auto      start  = pile.engine.snapshot();
    double          energy = 0;
    for (int step = 0; step < n_steps; ++step)
      {
        pile.engine.step();
        const auto snapshot = pile.engine.snapshot();
        averager.add(snapshot);
        energy = std::max(energy, pile.engine.kinetic_energy());
        for (std::size_t k = 0; k < y.size(); ++k)
          {
            for (std::size_t i = 0; i < snapshot.n_disks(); ++i)
              if (!snapshot.is_wall[i])
                balance.weight_above[k] +=
                  pi * std::pow(snapshot.radius[i], 2) *
                  (1 - phi.cumulative(y[k] - snapshot.position[i].y())) /
                  (L * n_steps);
            for (const auto &c : snapshot.contacts)
              {
                const double a   = y[k] - snapshot.position[c.i].y(),
                             b   = a - c.branch.y();
                const double seg = phi.segment_mean(a, b);
                balance.antisymmetric_bound[k] +=
                  std::abs(c.f_t) *
                  (snapshot.radius[c.i] * std::abs(seg - phi(a)) +
                   snapshot.radius[c.j] * std::abs(seg - phi(b))) /
                  (L * n_steps);
              }
          }
      }
    const auto end = pile.engine.snapshot();
    for (std::size_t i = 0; i < end.n_disks(); ++i)
      if (!end.is_wall[i])
        balance.inertia += pi * std::pow(end.radius[i], 2) *
                           (end.velocity[i] - start.velocity[i]).norm() /
                           (L * n_steps * pile.engine.settings().time_step);
    balance.inertia += 2 * energy * phi(0) / L;
    balance.mean    = averager.mean_fields();
    balance.profile = averager.profile();
    return balance;
  }
} // namespace

TEST(CoarseGraining, StaticPileCarriesTheWeightAboveUprightAndTilted)
{
  // Moreau-Jean applies each impulse to both bodies, so m (v+ - v-) = h m
  // g + sum r holds to rounding whatever the NLGS tolerance; the
  // coarse-grained contact stress then satisfies d/dy sigma(y, b) = -(1/L)
  // sum_k F_kb phi(y - y_k) exactly, and above the base's reach (3 w)
  // sigma(y, b) = -g_b W(y) + inertia (PileBalance). The measured errors
  // are ~2e-7 of W for an upright and ~8e-7 for a tilted pile, just below
  // the inertia bound; with 1e-4 as NLGS tolerance they would be 3e-4
  // (the creep). A transposed stress (f_a l_b) or the wrong sign fails.
  // The symmetric sigma_xy differs from sigma_yx by half the
  // antisymmetric part, within its torque-balance bound (measured: 0.4 %
  // of p upright, 4 % tilted, where friction is mobilised).
  Pile pile;
  auto s  = settings_for(CoarseGrainingKernel::gaussian, 1, 0, 21, 106);
  using F = CoarseGrainedFields;
  for (const double degrees : {0.0, 10.0})
    {
      SCOPED_TRACE(std::to_string(degrees) + " degrees");
      const double          theta = degrees * pi / 180;
      const Eigen::Vector2d g(std::sin(theta), -std::cos(theta));
      pile.settle(g);
      if (HasFatalFailure())
        return;
      const auto  balance = measure(pile, s, 100);
      const auto &m       = balance.mean;
      const auto &p       = balance.profile;
      const auto &W       = balance.weight_above;
      EXPECT_GT(W[0], 10.0); // 200 disks of mean area 0.81 over L = 12
      // Static: grains at ~1e-8 (a sliding pile would pass vacuously).
      EXPECT_LT(balance.inertia, 1e-5 * W[0]);
      // Rounding, and the contact ends: y_i + l_y with the mid-step branch
      // is off y_j by |v| h ~ 1e-10, which moves phi' ~ 0.24 by 1e-10.
      const double rounding  = 1e-9 * W[0];
      std::size_t  n_checked = 0;
      for (std::size_t k = 0; k < p.y.size(); ++k)
        {
          if (p.y[k] < 3 * s.width)
            continue; // the base's own forces are within the kernel
          const double tolerance = balance.inertia + rounding;
          const double sigma_yy  = m[F::contact_yy][k] + m[F::kinetic_yy][k];
          const double sigma_yx  = m[F::contact_yx][k] + m[F::kinetic_xy][k];
          EXPECT_NEAR(sigma_yy, -g.y() * W[k], tolerance) << p.y[k];
          EXPECT_NEAR(sigma_yx, -g.x() * W[k], tolerance) << p.y[k];
          const double couple = 0.5 * balance.antisymmetric_bound[k];
          EXPECT_NEAR(values(p, "sigma_xy")[k],
                      -g.x() * W[k],
                      tolerance + couple)
            << p.y[k];
          EXPECT_NEAR(values(p, "sigma_yy")[k], sigma_yy, 1e-12 * W[0]);
          if (W[k] > 1)
            EXPECT_NEAR(values(p, "tau_over_sigma_yy")[k],
                        -std::tan(theta),
                        (tolerance + couple) / sigma_yy)
              << p.y[k];
          ++n_checked;
        }
      EXPECT_GT(n_checked, 80u);
    }
}

TEST(CoarseGraining, TimeAveragedVelocityIsMassWeighted)
{
  // Two snapshots at the same point: two disks at v_x = 1, then one at
  // v_x = 4. Favre: <j>/<rho> = (2 + 4) / (2 + 1) = 2, not the mean of the
  // snapshots' u (2.5).
  dem::Snapshot a, b;
  a.cell_width = b.cell_width = 3;
  add_disk(a, {0.5, 5}, 0.5, false);
  add_disk(a, {1.5, 5}, 0.5, false);
  add_disk(b, {0.5, 5}, 0.5, false);
  for (auto &v : a.velocity)
    v = {1, 0};
  b.velocity[0] = {4, 0};
  ProfileAverager averager(
    settings_for(CoarseGrainingKernel::lucy, 1, 4, 6, 3));
  averager.add(a);
  averager.add(b);
  EXPECT_DOUBLE_EQ(values(averager.profile(), "u_x")[1], 2.0);
}

TEST(CoarseGraining, BlockErrorsMatchKnownNoise)
{
  // 400 snapshots of a square array (s = 1, 20 disks a row) with v_x = a y
  // + d, d independent (uniform, variance sigma^2) for every disk and
  // snapshot; blocks of 10: 40 blocks. With equal masses at fixed places,
  // u_x(y) = sum_i W_i(y) v_i, W_i = phi(y - y_i) / sum_k phi(y - y_k), is
  // linear in the noise: its standard error is sigma sqrt(sum_i W_i^2 /
  // n), the shear rate's sigma sqrt(sum_i D_i^2 / n) with D_i the central
  // difference of W_i. The block estimate scatters by 1/sqrt(2 (40 - 1))
  // = 11 % at a point: each within 40 % (3.5 standard deviations), the
  // mean ratio over the points (correlated over ~2 w: ~5 independent) within
  // 15 % (3 of them).
  const double sigma = 0.05, a = 0.2;
  auto         snapshot = rows_of_disks(20, 20, 0.5, 0, 1, 41);
  auto         s = settings_for(CoarseGrainingKernel::gaussian, 1, 15, 25, 21);
  s.snapshots_per_block = 10;
  ProfileAverager averager(s);
  std::mt19937_64 rng(8);
  const int       n = 400;
  for (int t = 0; t < n; ++t)
    {
      for (std::size_t i = 0; i < snapshot.n_disks(); ++i)
        snapshot.velocity[i].x() =
          a * snapshot.position[i].y() +
          sigma * std::sqrt(3.0) * (2 * uniform(rng) - 1);
      averager.add(snapshot);
    }
  ASSERT_EQ(averager.n_blocks(), 40u);

  const Kernel phi(s.kernel, s.width);
  const auto   weights = [&](double y) {
    std::vector<double> w(snapshot.n_disks());
    double              sum = 0;
    for (std::size_t i = 0; i < w.size(); ++i)
      sum += (w[i] = phi(y - snapshot.position[i].y()));
    for (auto &x : w)
      x /= sum;
    return w;
  };
  const auto   p     = averager.profile();
  const double dy    = p.y[1] - p.y[0];
  double       sum_u = 0, sum_rate = 0;
  std::size_t  n_rate = 0;
  for (std::size_t k = 0; k < p.y.size(); ++k)
    {
      const auto w       = weights(p.y[k]);
      double     squares = 0;
      for (const double x : w)
        squares += x * x;
      const double ratio_u =
        p.column("u_x").standard_error[k] / (sigma * std::sqrt(squares / n));
      EXPECT_NEAR(ratio_u, 1.0, 0.4) << p.y[k];
      sum_u += ratio_u;
      if (k == 0 || k + 1 == p.y.size())
        continue;
      const auto below = weights(p.y[k - 1]), above = weights(p.y[k + 1]);
      double     slopes = 0;
      for (std::size_t i = 0; i < w.size(); ++i)
        slopes += std::pow((above[i] - below[i]) / (2 * dy), 2);
      const double ratio_rate = p.column("shear_rate").standard_error[k] /
                                (sigma * std::sqrt(slopes / n));
      EXPECT_NEAR(ratio_rate, 1.0, 0.4) << p.y[k];
      sum_rate += ratio_rate;
      ++n_rate;
    }
  EXPECT_NEAR(sum_u / p.y.size(), 1.0, 0.15);
  EXPECT_NEAR(sum_rate / n_rate, 1.0, 0.15);
  // The mean itself: within 4 standard errors of a y.
  for (std::size_t k = 0; k < p.y.size(); ++k)
    EXPECT_NEAR(values(p, "u_x")[k],
                a * p.y[k],
                4 * p.column("u_x").standard_error[k]);
}

TEST(CoarseGraining, IncompleteBlockCountsInTheMeanOnly)
{
  // v_x = t in snapshot t = 0..44, blocks of 10: the mean is 22 (all 45),
  // the blocks' means 4.5, 14.5, 24.5, 34.5 give s.e. = sqrt(500/3 / 4).
  // With one complete block there is no error.
  auto s = settings_for(CoarseGrainingKernel::gaussian, 1, 4, 6, 3);
  s.snapshots_per_block = 10;
  ProfileAverager averager(s);
  auto            snapshot = rows_of_disks(5, 5, 0.5, 0, 1, 11);
  for (int t = 0; t < 45; ++t)
    {
      for (auto &v : snapshot.velocity)
        v = {double(t), 0};
      averager.add(snapshot);
      if (t == 14)
        {
          EXPECT_EQ(averager.n_blocks(), 1u);
          EXPECT_TRUE(
            std::isnan(averager.profile().column("u_x").standard_error[1]));
        }
    }
  EXPECT_EQ(averager.n_snapshots(), 45u);
  EXPECT_EQ(averager.n_blocks(), 4u);
  const auto  p = averager.profile();
  const auto &u = p.column("u_x");
  EXPECT_NEAR(u.value[1], 22.0, 1e-12);
  EXPECT_NEAR(u.standard_error[1], std::sqrt(500.0 / 3 / 4), 1e-12);
}

namespace
{
  /// A snapshot of a noisy series: rows of disks whose velocities and
  /// heights jitter, with a few contacts.
  dem::Snapshot
  noisy_snapshot(std::mt19937_64 &rng)
  {
    auto s = rows_of_disks(6, 6, 0.5, 0, 1, 12);
    for (std::size_t i = 0; i < s.n_disks(); ++i)
      {
        s.position[i].y() += 0.1 * uniform(rng);
        s.velocity[i] = {uniform(rng) + 0.1 * s.position[i].y(),
                         uniform(rng) - 0.5};
      }
    for (std::size_t i = 0; i + 6 < s.n_disks(); i += 5)
      add_contact(s, i, i + 6, {0.1, 1.0}, uniform(rng), 0.2 * uniform(rng));
    return s;
  }

  std::string
  saved(const ProfileAverager &averager)
  {
    std::ostringstream out;
    averager.save(out);
    return out.str();
  }

  bool
  same_bits(const std::vector<double> &a, const std::vector<double> &b)
  {
    return a.size() == b.size() &&
           std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
  }
} // namespace

TEST(CoarseGraining, CheckpointResumesBitForBit)
{
  // Saved in the middle of a block (17 of 30 snapshots, blocks of 7) and
  // continued in a new averager: the same state, the same profile to the
  // bit, standard errors included.
  auto s = settings_for(CoarseGrainingKernel::lucy, 1.5, 1, 10, 31);
  s.snapshots_per_block = 7;
  std::mt19937_64            rng(21);
  std::vector<dem::Snapshot> series;
  for (int t = 0; t < 30; ++t)
    series.push_back(noisy_snapshot(rng));

  ProfileAverager whole(s), first(s), resumed(s);
  for (const auto &snapshot : series)
    whole.add(snapshot);
  for (int t = 0; t < 17; ++t)
    first.add(series[t]);
  std::istringstream in(saved(first));
  resumed.load(in);
  for (int t = 17; t < 30; ++t)
    resumed.add(series[t]);

  EXPECT_EQ(saved(resumed), saved(whole));
  const auto a = whole.profile(0.5), b = resumed.profile(0.5);
  ASSERT_EQ(a.columns.size(), b.columns.size());
  for (std::size_t c = 0; c < a.columns.size(); ++c)
    {
      EXPECT_TRUE(same_bits(a.columns[c].value, b.columns[c].value))
        << a.columns[c].name;
      EXPECT_TRUE(
        same_bits(a.columns[c].standard_error, b.columns[c].standard_error))
        << a.columns[c].name;
    }
  EXPECT_EQ(resumed.n_blocks(), 4u);
}

TEST(CoarseGraining, CorruptOrForeignCheckpointIsRefused)
{
  const auto s = settings_for(CoarseGrainingKernel::gaussian, 1, 1, 10, 20);
  std::mt19937_64 rng(4);
  ProfileAverager averager(s);
  for (int t = 0; t < 12; ++t)
    averager.add(noisy_snapshot(rng));
  const std::string good = saved(averager);

  ProfileAverager target(s);
  target.add(noisy_snapshot(rng));
  const std::string before = saved(target);
  const auto refused = [&](const std::string &bytes, ProfileAverager &into) {
    std::istringstream in(bytes);
    EXPECT_THROW(into.load(in), std::runtime_error);
  };
  // Truncated anywhere, even just before the end tag.
  for (const std::size_t length :
       {std::size_t(3), good.size() / 2, good.size() - 40, good.size() - 1})
    refused(good.substr(0, length), target);
  // Another section (a shear time series' checkpoint).
  std::ostringstream foreign;
  coupling::ShearTimeSeries().save(foreign);
  refused(foreign.str(), target);
  // Other settings: another grid, another kernel.
  auto other = s;
  other.n_points += 1;
  ProfileAverager other_grid(other);
  refused(good, other_grid);
  other        = s;
  other.kernel = CoarseGrainingKernel::lucy;
  ProfileAverager other_kernel(other);
  refused(good, other_kernel);
  // A flipped byte in the snapshot count (after the tag and settings).
  std::string flipped = good;
  flipped[8 + std::strlen("cohflow coarse-graining averager v1") + 60] ^= 1;
  refused(flipped, target);
  // A refused load leaves the averager as it was.
  EXPECT_EQ(saved(target), before);
  EXPECT_EQ(target.n_snapshots(), 1u);
}

TEST(CoarseGraining, SettingsValidationNamesTheField)
{
  EXPECT_NO_THROW(CoarseGrainingSettings().validate());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<
    std::pair<std::string, std::function<void(CoarseGrainingSettings &)>>>
    cases = {
      {"kernel",
       [](auto &s) { s.kernel = static_cast<CoarseGrainingKernel>(7); }},
      {"width", [](auto &s) { s.width = 0; }},
      {"width", [&](auto &s) { s.width = nan; }},
      {"y_min",
       [](auto &s) { s.y_min = -std::numeric_limits<double>::infinity(); }},
      {"y_max", [](auto &s) { s.y_max = s.y_min; }},
      {"n_points", [](auto &s) { s.n_points = 1; }},
      {"density", [](auto &s) { s.density = -1; }},
      {"mean_diameter", [](auto &s) { s.mean_diameter = 0; }},
      {"snapshots_per_block", [](auto &s) { s.snapshots_per_block = 0; }}};
  for (const auto &[field, spoil] : cases)
    {
      CoarseGrainingSettings s;
      spoil(s);
      try
        {
          s.validate();
          ADD_FAILURE() << field << " accepted";
        }
      catch (const std::invalid_argument &e)
        {
          EXPECT_NE(std::string(e.what()).find("CoarseGrainingSettings." +
                                               field + ":"),
                    std::string::npos)
            << e.what();
        }
      EXPECT_THROW(ProfileAverager{s}, std::invalid_argument) << field;
    }
}

TEST(CoarseGraining, KernelNamesRoundTrip)
{
  EXPECT_EQ(dem::name_of(CoarseGrainingKernel::gaussian), "Gaussian");
  EXPECT_EQ(dem::name_of(CoarseGrainingKernel::lucy), "Lucy");
  for (const auto k :
       {CoarseGrainingKernel::gaussian, CoarseGrainingKernel::lucy})
    EXPECT_EQ(dem::value_named<CoarseGrainingKernel>(dem::name_of(k)), k);
  EXPECT_EQ(dem::names_of<CoarseGrainingKernel>("|"), "Gaussian|Lucy");
  EXPECT_THROW(dem::value_named<CoarseGrainingKernel>("Wendland"),
               std::invalid_argument);
}

TEST(CoarseGraining, RatiosAreNaNWhereThereIsNoMaterial)
{
  // Two disks in contact at y = 5 and 6 (f_n = 2, vertical), Lucy kernel
  // of reach 0.4: at y = 5.5 only sigma_yy = 2/L is non-zero, so p = q =
  // 1/L, mu = 1, eta = f_c / (p d); far from them rho = p = 0 and every
  // ratio is NaN while the fields themselves are 0.
  dem::Snapshot snapshot;
  snapshot.cell_width = 2;
  add_disk(snapshot, {1, 5}, 0.5, false);
  add_disk(snapshot, {1, 6}, 0.5, false);
  add_contact(snapshot, 0, 1, {0, 1}, 2.0, 0);
  const auto      s = settings_for(CoarseGrainingKernel::lucy, 0.4, 0, 11, 23);
  ProfileAverager averager(s);
  EXPECT_THROW(averager.profile(), std::logic_error);
  averager.add(snapshot);
  EXPECT_FALSE(averager.profile().has("adhesion_index"));
  const auto        p      = averager.profile(0.3);
  const std::size_t middle = 11, far = 2; // y = 5.5 and 1
  ASSERT_DOUBLE_EQ(p.y[middle], 5.5);
  EXPECT_DOUBLE_EQ(values(p, "p")[middle], 1 / snapshot.cell_width);
  EXPECT_DOUBLE_EQ(values(p, "mu")[middle], 1.0);
  EXPECT_DOUBLE_EQ(values(p, "tau_over_sigma_yy")[middle], 0.0);
  EXPECT_DOUBLE_EQ(values(p, "adhesion_index")[middle], 0.3 * 2);
  EXPECT_EQ(values(p, "inertial_number")[middle], 0.0); // at rest
  for (const char *name : {"u_x",
                           "u_y",
                           "mu",
                           "tau_over_sigma_yy",
                           "inertial_number",
                           "adhesion_index"})
    EXPECT_TRUE(std::isnan(values(p, name)[far])) << name;
  for (const char *name : {"solid_fraction", "mass_density", "p", "q"})
    EXPECT_EQ(values(p, name)[far], 0.0) << name;
  try
    {
      p.column("porosity");
      ADD_FAILURE() << "an unknown column was found";
    }
  catch (const std::out_of_range &e)
    {
      EXPECT_NE(std::string(e.what()).find("porosity"), std::string::npos);
    }

  std::ostringstream csv;
  p.write_csv(csv);
  const std::string text = csv.str();
  EXPECT_EQ(text.rfind("y,u_x,u_x_se,u_y,u_y_se,solid_fraction,", 0), 0u);
  EXPECT_NE(text.find(",adhesion_index,adhesion_index_se\n"),
            std::string::npos);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 24);
  EXPECT_NE(text.find("nan"), std::string::npos);
}
