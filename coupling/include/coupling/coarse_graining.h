#pragma once

// Coarse graining of a DEM flow into profiles across it, for the comparison
// of the continuum with DEM (docs/coarse_graining.md). The flow is periodic
// in x with the period L of the snapshot and the profiles are functions of
// y: each grain is spread over y by a 1D kernel phi of integral 1, each
// contact along its branch (the line integral), and sums are divided by L.
//
// - Wall disks carry no mass, momentum or kinetic stress; their contacts
//   with grains count in the contact stress (the line integral along the
//   branch of a wall-grain contact is what the grain feels); wall-wall
//   contacts are skipped.
// - Stress tensors follow dem/measurements.h: sigma(a, b) = (1/L) sum_c l_a
//   f_b (...), f the force on j from i, l the branch from i to j, so that
//   compression is positive; the kinetic stress sum m v'_a v'_b is positive
//   too. sigma(y, b) is the b-force per length that the material below a
//   level exerts on the material above it: in a static layer under gravity
//   g, sigma(y, b) = -g_b * (mass per length above).
// - Time averages are plain means of the per-snapshot fields, the velocity
//   Favre-averaged (<j>/<rho>); derived quantities (ratios, the shear rate)
//   come from the averaged fields. Standard errors come from blocks of
//   consecutive snapshots.

#include <dem/enum_names.h>
#include <dem/snapshot.h>

#include <array>
#include <cstddef>
#include <iosfwd>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace cohflow::coupling
{
  enum class CoarseGrainingKernel : unsigned int
  {
    /// exp(-x^2 / 2 w^2), cut at |x| = 3 w and renormalised to integral 1.
    gaussian = 0,
    /// Lucy's polynomial (5 / 4c) (1 + 3 r)(1 - r)^3, r = |x| / c < 1:
    /// compact, twice continuously differentiable.
    lucy = 1
  };
} // namespace cohflow::coupling

namespace cohflow::dem
{
  /// "Gaussian" or "Lucy" (the parameter-file names).
  template <>
  struct EnumNames<coupling::CoarseGrainingKernel>
  {
    static constexpr const char *noun = "coarse-graining kernel";
    static constexpr std::array<NamedValue<coupling::CoarseGrainingKernel>, 2>
    rows()
    {
      return {{{coupling::CoarseGrainingKernel::gaussian, "Gaussian"},
               {coupling::CoarseGrainingKernel::lucy, "Lucy"}}};
    }
  };
} // namespace cohflow::dem

namespace cohflow::coupling
{
  struct CoarseGrainingSettings
  {
    CoarseGrainingKernel kernel = CoarseGrainingKernel::gaussian;
    /// Gaussian: standard deviation w (cut at 3 w); Lucy: support radius c.
    double width = 1;
    /// Evaluation points: n_points uniformly spaced, both ends included.
    double      y_min    = 0;
    double      y_max    = 1;
    std::size_t n_points = 100;
    /// Areal grain density: a disk of radius r has the mass density pi r^2.
    double density = 1;
    /// d of the local inertial number and adhesion index.
    double mean_diameter = 1;
    /// Snapshots per block of the standard errors.
    std::size_t snapshots_per_block = 10;

    /// Throws std::invalid_argument naming the first bad field.
    void
    validate() const;

    /// The evaluation points.
    std::vector<double>
    points() const;

    bool
    operator==(const CoarseGrainingSettings &other) const;
  };

  /// The kernel of a setting: phi(x) of integral 1, even, zero for |x| >=
  /// reach().
  class Kernel
  {
  public:
    Kernel(CoarseGrainingKernel type, double width);

    double
    operator()(double x) const;

    /// The integral of phi from -infinity to x (exact).
    double
    cumulative(double x) const;

    /// The mean of phi over the segment between a and b (either order):
    /// the weight of a contact's line integral, with a = y - y_i, b = y -
    /// y_j. Exact to 1e-10 of phi(0): the point value at the midpoint
    /// for |a - b| < 1e-5 width, where the difference of cumulative()
    /// would lose the digits.
    double
    segment_mean(double a, double b) const;

    double
    reach() const
    {
      return reach_;
    }

    /// The second moment of phi: a profile u(y) is smoothed into u +
    /// variance() u'' / 2 + ... (0.97334 w^2 for the cut Gaussian, 2 c^2 /
    /// 21 for Lucy).
    double
    variance() const;

  private:
    CoarseGrainingKernel type_;
    double               width_;
    double               reach_;
  };

  /// The additive fields of one snapshot, or their mean over snapshots, one
  /// value per evaluation point. Tensors as dem::stress_tensor (index a the
  /// branch or velocity, b the force or velocity component); the kinetic
  /// stress is symmetric and stored once.
  struct CoarseGrainedFields
  {
    enum Field : unsigned int
    {
      mass_density,
      solid_fraction,
      momentum_x,
      momentum_y,
      contact_xx,
      contact_xy,
      contact_yx,
      contact_yy,
      kinetic_xx,
      kinetic_xy,
      kinetic_yy,
      n_fields
    };

    explicit CoarseGrainedFields(std::size_t n_points = 0);

    std::size_t
    n_points() const
    {
      return values[0].size();
    }

    std::vector<double> &
    operator[](Field f)
    {
      return values[f];
    }

    const std::vector<double> &
    operator[](Field f) const
    {
      return values[f];
    }

    Eigen::Matrix2d
    contact_stress(std::size_t k) const;

    Eigen::Matrix2d
    kinetic_stress(std::size_t k) const;

    CoarseGrainedFields &
    operator+=(const CoarseGrainedFields &other);

    CoarseGrainedFields &
    operator*=(double factor);

    std::array<std::vector<double>, n_fields> values;
  };

  /// The fields of one snapshot at settings.points(). The kinetic stress
  /// uses v' = v_i - u(y_i) with u = j / rho of this snapshot evaluated at
  /// the grain's own height (rho(y_i) > 0: the grain itself contributes).
  /// Throws std::invalid_argument for a snapshot without a periodic width.
  CoarseGrainedFields
  coarse_grain(const dem::Snapshot          &snapshot,
               const CoarseGrainingSettings &settings);

  struct ProfileColumn
  {
    std::string         name;
    std::vector<double> value;
    std::vector<double> standard_error; ///< NaN without two blocks
  };

  struct CoarseGrainedProfile
  {
    std::vector<double>        y;
    std::vector<ProfileColumn> columns;

    /// Throws std::out_of_range naming @p name.
    const ProfileColumn &
    column(const std::string &name) const;

    bool
    has(const std::string &name) const;

    /// A header line "y,name,name_se,..." and one line per point; NaN is
    /// written "nan".
    void
    write_csv(std::ostream &out) const;
  };

  /// The profile of (time-averaged) @p fields: u_x, u_y, solid_fraction,
  /// mass_density, the symmetric parts sigma_xx, sigma_yy, sigma_xy of the
  /// total stress and of its contact (sigma_c_*) and kinetic (sigma_k_*)
  /// parts, p, q, mu = q/p, tau_over_sigma_yy = sigma_xy / sigma_yy,
  /// shear_rate = du_x/dy, inertial_number and, for @p adhesion_force > 0,
  /// adhesion_index = adhesion_force / (p d). A ratio whose denominator is
  /// not positive (rho, p, sigma_yy) is NaN. Standard errors are NaN.
  CoarseGrainedProfile
  derive_profile(const CoarseGrainedFields    &fields,
                 const CoarseGrainingSettings &settings,
                 double                        adhesion_force = 0);

  /// Time average of the fields of a series of snapshots, with standard
  /// errors from blocks of settings.snapshots_per_block consecutive
  /// snapshots: the derived quantity of each complete block's mean fields,
  /// s.e. = (sample std over blocks) / sqrt(n_blocks). The snapshots of an
  /// incomplete last block count in the mean, not in the errors.
  class ProfileAverager
  {
  public:
    /// Throws std::invalid_argument for invalid settings.
    explicit ProfileAverager(const CoarseGrainingSettings &settings);

    void
    add(const dem::Snapshot &snapshot);

    std::size_t
    n_snapshots() const
    {
      return n_snapshots_;
    }

    /// Complete blocks.
    std::size_t
    n_blocks() const
    {
      return block_means_.size();
    }

    const CoarseGrainingSettings &
    settings() const
    {
      return settings_;
    }

    /// The mean fields over all snapshots; throws std::logic_error before
    /// the first.
    CoarseGrainedFields
    mean_fields() const;

    /// derive_profile() of the mean fields, with the blocks' standard
    /// errors; @p adhesion_force is f_c of a pair of mean disks.
    CoarseGrainedProfile
    profile(double adhesion_force = 0) const;

    /// Binary state for checkpoints: a loaded averager continues
    /// bit-identically. load() refuses (std::runtime_error) foreign or
    /// corrupt data and data written with other settings, and leaves the
    /// averager unchanged then.
    void
    save(std::ostream &out) const;

    void
    load(std::istream &in);

  private:
    CoarseGrainingSettings           settings_;
    std::size_t                      n_snapshots_ = 0;
    CoarseGrainedFields              sum_;       ///< over all snapshots
    CoarseGrainedFields              block_sum_; ///< of the open block
    std::size_t                      in_block_ = 0;
    std::vector<CoarseGrainedFields> block_means_;
  };
} // namespace cohflow::coupling
