#pragma once

// Measurements of a plane-shear cell, as pure functions of a Snapshot (the
// engine-independent state). Every rule that a number depends on is stated
// here and in docs/shear.md:
//
// - Control volume: the y-band between the two wall surfaces (highest top of
//   a bottom-wall disk, lowest bottom of a top-wall disk) shrunk by an
//   exclusion distance at each side.
// - Stress: sigma_ab = (1/A) sum_c w_c l_a f_b, f the force on j from i, l the
//   branch vector from i to j, A = L_x * height of the band. A contact
//   straddling a band boundary counts with w_c = the fraction of its branch
//   segment inside the band (exact for a slab: it is the line-integral form
//   of the stress); w_c = 1 inside, 0 outside. Compression is positive.
// - p = (s1 + s2)/2, q = (s1 - s2)/2 of the symmetric part of sigma.
// - Packing fraction: exact areas of the disk-slab intersections / band area.
// - A contact is force-bearing when |f| > threshold * <|f|> (mean over all
//   active contacts of the snapshot); tension counts (adhesive contacts bear
//   force).
// - Z and the floating fraction are over non-wall disks whose centre is in
//   the band; a disk floats when it has fewer than 2 force-bearing contacts.
// - Fabric F = <n (x) n> over force-bearing contacts whose contact point is
//   in the band; a_c = 2 (F1 - F2), theta_c = direction of the major
//   eigenvector in [0, pi), so that P(theta) = [1 + a_c cos 2(theta -
//   theta_c)]/pi.
// - Velocity profile: area-weighted mean v_x of non-wall disks binned by
//   centre in n equal bins between the wall surfaces; the shear rate is the
//   weighted least-squares slope over the bins whose centre is in the band.

#include <dem/snapshot.h>

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

namespace cohflow::dem
{
  /// A horizontal band y_min <= y <= y_max, periodic in x.
  struct Band
  {
    double y_min = 0;
    double y_max = 0;

    double
    height() const
    {
      return y_max - y_min;
    }

    bool
    contains(double y) const
    {
      return y >= y_min && y <= y_max;
    }
  };

  /// The band between the inner surfaces of the bottom and the top wall.
  /// Wall disks are split into the two walls at the midpoint of their
  /// y-range. Throws std::invalid_argument without two walls.
  Band
  gap_between_walls(const Snapshot &snapshot);

  /// The gap between the walls shrunk by @p exclusion at each side. Throws
  /// std::invalid_argument if nothing is left.
  Band
  control_volume(const Snapshot &snapshot, double exclusion);

  /// Fraction of the segment from y_a to y_b that lies in @p band (for a
  /// horizontal segment: 1 inside, 0 outside).
  double
  fraction_inside(double y_a, double y_b, const Band &band);

  /// sigma_ab = (1/A) sum_c w_c l_a f_b with the rule of the file comment.
  Eigen::Matrix2d
  stress_tensor(const Snapshot &snapshot, const Band &band);

  struct StressInvariants
  {
    double p = 0; ///< (s1 + s2)/2
    double q = 0; ///< (s1 - s2)/2 >= 0
    /// Direction of the major principal stress in [0, pi).
    double major_direction = 0;

    double
    ratio() const
    {
      return q / p;
    }
  };

  /// Invariants of the symmetric part of @p sigma.
  StressInvariants
  invariants(const Eigen::Matrix2d &sigma);

  /// Area of the disk (centre height @p y, radius @p r) between y_min and
  /// y_max: the exact circular-segment formula.
  double
  area_in_band(double y, double r, const Band &band);

  /// Solid area in the band over the band area (all disks, walls included,
  /// so that a band that touches a wall is still measured honestly).
  double
  packing_fraction(const Snapshot &snapshot, const Band &band);

  /// Which contacts of @p snapshot bear force: |f| > @p relative_threshold
  /// times the mean |f| over all its contacts.
  std::vector<bool>
  force_bearing(const Snapshot &snapshot, double relative_threshold);

  struct Connectivity
  {
    double      coordination      = 0; ///< Z: mean force-bearing contacts
    double      floating_fraction = 0; ///< share with < 2 of them
    std::size_t n_disks           = 0; ///< disks counted
  };

  /// Z and floating fraction over the non-wall disks centred in @p band.
  Connectivity
  connectivity(const Snapshot          &snapshot,
               const Band              &band,
               const std::vector<bool> &bearing);

  /// The force network of a time interval: per pair of disks, the mean of
  /// |f| over the interval's steps (the steps added). A rigid collision
  /// carries its impulse J within one step whatever the step h, so the
  /// pair it joins has the mean force J / T over an interval T for every h,
  /// while a single snapshot sees it with a probability ~ h / T: Z and the
  /// floating fraction of this network do not depend on h (they depend on
  /// the interval, stated with them), those of a snapshot do.
  class IntervalNetwork
  {
  public:
    void
    add(const Snapshot &snapshot);

    void
    reset();

    std::size_t
    n_steps() const
    {
      return steps;
    }

    /// Z and floating fraction of the pairs whose mean force exceeds
    /// @p relative_threshold times the mean over the interval's pairs
    /// (force_bearing()'s rule on the interval's means), over the
    /// non-wall disks of @p snapshot (the interval's last) centred in
    /// @p band.
    Connectivity
    connectivity(const Snapshot &snapshot,
                 const Band     &band,
                 double          relative_threshold) const;

  private:
    std::unordered_map<std::uint64_t, double> force_sum; ///< by pair
    std::size_t                               steps = 0;
  };

  struct Fabric
  {
    Eigen::Matrix2d tensor     = Eigen::Matrix2d::Zero();
    double          anisotropy = 0; ///< a_c = 2 (F1 - F2)
    double          direction  = 0; ///< theta_c in [0, pi)
    std::size_t     n_contacts = 0;
  };

  /// Fabric of a set of unit normals (sign does not matter).
  Fabric
  fabric(const std::vector<Eigen::Vector2d> &normals);

  /// Fabric of the force-bearing contacts whose contact point is in @p band.
  Fabric
  fabric(const Snapshot          &snapshot,
         const Band              &band,
         const std::vector<bool> &bearing);

  /// v_x(y) on bins of equal height covering a band.
  struct VelocityProfile
  {
    std::vector<double> y;      ///< bin centres
    std::vector<double> vx;     ///< area-weighted mean v_x (0 if empty)
    std::vector<double> weight; ///< solid area of the disks in the bin
  };

  /// Profile of the non-wall disks over @p n_bins bins covering @p span.
  VelocityProfile
  velocity_profile(const Snapshot &snapshot,
                   const Band     &span,
                   std::size_t     n_bins);

  struct LinearFit
  {
    double      slope     = 0;
    double      intercept = 0;
    double      r_squared = 0; ///< weighted coefficient of determination
    std::size_t n_points  = 0;
  };

  /// Weighted least squares y = slope x + intercept over points with
  /// positive weight. Fewer than 2 such points (or all x equal) give a fit
  /// with n_points < 2 and slope 0.
  LinearFit
  fit_line(const std::vector<double> &x,
           const std::vector<double> &y,
           const std::vector<double> &weight);

  /// fit_line() restricted to the bins of @p profile centred in @p band.
  LinearFit
  fit_profile(const VelocityProfile &profile, const Band &band);

  /// When a velocity profile is not linear: either its linear fit over the
  /// control volume explains less than min_r_squared of the variance, or
  /// the band split into n_segments equal parts has local slopes whose
  /// largest/smallest ratio exceeds max_slope_ratio (a non-positive local
  /// slope counts as an infinite ratio). Evaluate it on a time-averaged
  /// profile: one record is too noisy.
  struct BandRule
  {
    double       min_r_squared   = 0.9;
    double       max_slope_ratio = 3.0;
    unsigned int n_segments      = 3;
  };

  struct BandCheck
  {
    bool   shear_band  = false;
    double r_squared   = 0;
    double slope_ratio = 0; ///< largest/smallest local slope (inf if <= 0)
  };

  BandCheck
  detect_shear_band(const VelocityProfile &profile,
                    const Band            &band,
                    const BandRule        &rule = BandRule());

  /// I = gamma_dot d sqrt(rho / sigma) (the paper's eq. 2).
  double
  inertial_number(double shear_rate,
                  double mean_diameter,
                  double density,
                  double normal_stress);

  /// Adhesion index eta = fc / (p d) for the adhesion force between two
  /// disks of the mean diameter d: fc = 2 pi chi (d/2), so eta = pi chi / p.
  /// With p the measured mean stress this is the measured eta; with sigma_n
  /// it is the nominal one.
  double
  adhesion_index(double chi, double pressure);

  /// What measure() needs besides the snapshot.
  struct MeasurementSettings
  {
    double      wall_exclusion  = 2.0;  ///< excluded at each wall
    double      force_threshold = 1e-3; ///< relative, see force_bearing()
    std::size_t n_profile_bins  = 20;
    double      mean_diameter   = 1.0;
    double      density         = 1.0;
    double      normal_stress   = 1.0; ///< imposed sigma_n
    double      chi             = 0.0; ///< adhesion line energy
  };

  /// Mean of the control-volume stress over successive snapshots, e.g.
  /// the time steps of a record interval. Forces are impulses / h in
  /// contact dynamics and one step's network is intermittent (p of a
  /// single step swings between 0 and 10 sigma_n in a dense flow at
  /// I = 0.1); the mean over equal steps is the momentum flux of the
  /// interval, the stress the walls feel.
  class StressAverage
  {
  public:
    explicit StressAverage(double wall_exclusion)
      : exclusion(wall_exclusion)
    {}

    void
    add(const Snapshot &snapshot);

    std::size_t
    n() const
    {
      return count;
    }

    /// Throws std::logic_error when nothing was added.
    Eigen::Matrix2d
    mean() const;

    void
    reset()
    {
      sum   = Eigen::Matrix2d::Zero();
      count = 0;
    }

  private:
    double          exclusion;
    Eigen::Matrix2d sum   = Eigen::Matrix2d::Zero();
    std::size_t     count = 0;
  };

  /// Everything measured in one record.
  struct CellMeasurement
  {
    double time = 0;
    /// The stress used for p, q: the snapshot's own, or the interval mean
    /// passed to measure().
    Eigen::Matrix2d  stress         = Eigen::Matrix2d::Zero();
    Eigen::Matrix2d  instant_stress = Eigen::Matrix2d::Zero();
    StressInvariants invariants;
    double           packing_fraction = 0;
    Connectivity     connectivity; ///< of the snapshot's force network
    /// Of the record interval's network (IntervalNetwork): set by the
    /// recorder, which sees the interval's steps.
    Connectivity    interval_connectivity;
    Fabric          fabric;
    VelocityProfile profile;             ///< between the wall surfaces
    LinearFit       profile_fit;         ///< over the control volume
    double          inertial_number = 0; ///< from the measured slope, sigma_n
    double          adhesion_index  = 0; ///< with the measured p
    Band            gap;                 ///< between the wall surfaces
    Band            control_volume;
  };

  /// All measurements of one snapshot, the stress from its own forces.
  CellMeasurement
  measure(const Snapshot &snapshot, const MeasurementSettings &settings);

  /// The same with p, q, q/p and eta from @p mean_stress (a StressAverage
  /// over the record interval); instant_stress keeps the snapshot's own.
  CellMeasurement
  measure(const Snapshot            &snapshot,
          const MeasurementSettings &settings,
          const Eigen::Matrix2d     &mean_stress);
} // namespace cohflow::dem
