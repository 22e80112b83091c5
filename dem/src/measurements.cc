#include <dem/measurements.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Eigenvalues>

namespace cohflow::dem
{
  namespace
  {
    constexpr double pi = 3.14159265358979323846;

    // Direction in [0, pi) of the major eigenvector of a symmetric 2x2
    // tensor, from the angle of its deviatoric part.
    double
    major_axis(const Eigen::Matrix2d &s)
    {
      double angle = 0.5 * std::atan2(2.0 * s(0, 1), s(0, 0) - s(1, 1));
      if (angle < 0)
        angle += pi;
      return angle;
    }

    // Half the eigenvalue difference of a symmetric 2x2 tensor.
    double
    half_difference(const Eigen::Matrix2d &s)
    {
      return std::hypot(0.5 * (s(0, 0) - s(1, 1)), s(0, 1));
    }

    Eigen::Vector2d
    contact_point(const Snapshot &snapshot, const ContactRecord &c)
    {
      return snapshot.position[c.i] +
             (snapshot.radius[c.i] + 0.5 * c.gap) * c.normal;
    }
  } // namespace

  Band
  gap_between_walls(const Snapshot &snapshot)
  {
    double lowest  = std::numeric_limits<double>::infinity();
    double highest = -lowest;
    for (std::size_t k = 0; k < snapshot.n_disks(); ++k)
      if (snapshot.is_wall[k])
        {
          lowest  = std::min(lowest, snapshot.position[k].y());
          highest = std::max(highest, snapshot.position[k].y());
        }
    if (!(highest > lowest))
      throw std::invalid_argument(
        "the snapshot has no bottom and top wall to measure between");
    const double split = 0.5 * (lowest + highest);
    Band         gap{-std::numeric_limits<double>::infinity(),
             std::numeric_limits<double>::infinity()};
    for (std::size_t k = 0; k < snapshot.n_disks(); ++k)
      if (snapshot.is_wall[k])
        {
          const double y = snapshot.position[k].y(), r = snapshot.radius[k];
          if (y < split)
            gap.y_min = std::max(gap.y_min, y + r);
          else
            gap.y_max = std::min(gap.y_max, y - r);
        }
    return gap;
  }

  Band
  control_volume(const Snapshot &snapshot, double exclusion)
  {
    const Band gap = gap_between_walls(snapshot);
    const Band band{gap.y_min + exclusion, gap.y_max - exclusion};
    if (!(band.height() > 0))
      throw std::invalid_argument(
        "the wall exclusion leaves no control volume: gap height " +
        std::to_string(gap.height()) + ", excluded 2 x " +
        std::to_string(exclusion));
    return band;
  }

  double
  fraction_inside(double y_a, double y_b, const Band &band)
  {
    const double lo = std::min(y_a, y_b), hi = std::max(y_a, y_b);
    if (hi == lo)
      return band.contains(lo) ? 1.0 : 0.0;
    const double overlap = std::min(hi, band.y_max) - std::max(lo, band.y_min);
    return std::max(0.0, overlap) / (hi - lo);
  }

  Eigen::Matrix2d
  stress_tensor(const Snapshot &snapshot, const Band &band)
  {
    if (!(snapshot.cell_width > 0))
      throw std::invalid_argument(
        "stress_tensor needs a periodic cell width to form the area");
    Eigen::Matrix2d sum = Eigen::Matrix2d::Zero();
    for (const auto &c : snapshot.contacts)
      {
        const double y_i = snapshot.position[c.i].y();
        const double w   = fraction_inside(y_i, y_i + c.branch.y(), band);
        if (w > 0)
          sum += w * c.branch * c.force().transpose();
      }
    return sum / (snapshot.cell_width * band.height());
  }

  StressInvariants
  invariants(const Eigen::Matrix2d &sigma)
  {
    const Eigen::Matrix2d s = 0.5 * (sigma + sigma.transpose());
    StressInvariants      result;
    result.p               = 0.5 * s.trace();
    result.q               = half_difference(s);
    result.major_direction = major_axis(s);
    return result;
  }

  double
  area_in_band(double y, double r, const Band &band)
  {
    // Area of the part of the disk below height y + t, |t| <= r.
    const auto below = [r](double t) {
      t = std::clamp(t, -r, r);
      return r * r * (0.5 * pi + std::asin(t / r)) +
             t * std::sqrt(std::max(0.0, r * r - t * t));
    };
    return std::max(0.0, below(band.y_max - y) - below(band.y_min - y));
  }

  double
  packing_fraction(const Snapshot &snapshot, const Band &band)
  {
    double solid = 0;
    for (std::size_t k = 0; k < snapshot.n_disks(); ++k)
      solid += area_in_band(snapshot.position[k].y(), snapshot.radius[k], band);
    return solid / (snapshot.cell_width * band.height());
  }

  std::vector<bool>
  force_bearing(const Snapshot &snapshot, double relative_threshold)
  {
    double mean = 0;
    for (const auto &c : snapshot.contacts)
      mean += c.force().norm();
    if (!snapshot.contacts.empty())
      mean /= snapshot.contacts.size();
    std::vector<bool> bearing(snapshot.contacts.size());
    for (std::size_t k = 0; k < bearing.size(); ++k)
      bearing[k] =
        snapshot.contacts[k].force().norm() > relative_threshold * mean &&
        mean > 0;
    return bearing;
  }

  Connectivity
  connectivity(const Snapshot          &snapshot,
               const Band              &band,
               const std::vector<bool> &bearing)
  {
    std::vector<unsigned int> n_contacts(snapshot.n_disks(), 0);
    for (std::size_t k = 0; k < snapshot.contacts.size(); ++k)
      if (bearing[k])
        {
          ++n_contacts[snapshot.contacts[k].i];
          ++n_contacts[snapshot.contacts[k].j];
        }
    Connectivity result;
    std::size_t  total = 0, floating = 0;
    for (std::size_t k = 0; k < snapshot.n_disks(); ++k)
      if (!snapshot.is_wall[k] && band.contains(snapshot.position[k].y()))
        {
          ++result.n_disks;
          total += n_contacts[k];
          floating += n_contacts[k] < 2;
        }
    if (result.n_disks > 0)
      {
        result.coordination      = double(total) / result.n_disks;
        result.floating_fraction = double(floating) / result.n_disks;
      }
    return result;
  }

  namespace
  {
    std::uint64_t
    pair_key(std::size_t i, std::size_t j)
    {
      return (std::uint64_t(std::min(i, j)) << 32) | std::max(i, j);
    }
  } // namespace

  void
  IntervalNetwork::add(const Snapshot &snapshot)
  {
    for (const auto &c : snapshot.contacts)
      force_sum[pair_key(c.i, c.j)] += c.force().norm();
    ++steps;
  }

  void
  IntervalNetwork::reset()
  {
    force_sum.clear();
    steps = 0;
  }

  Connectivity
  IntervalNetwork::connectivity(const Snapshot &snapshot,
                                const Band     &band,
                                double          relative_threshold) const
  {
    double mean = 0;
    for (const auto &[key, sum] : force_sum)
      mean += sum;
    if (!force_sum.empty())
      mean /= force_sum.size();
    // The interval's bearing pairs as contacts of the last snapshot, for
    // the snapshot rule's count.
    Snapshot pairs;
    pairs.position = snapshot.position;
    pairs.is_wall  = snapshot.is_wall;
    pairs.radius   = snapshot.radius;
    std::vector<bool> bearing;
    for (const auto &[key, sum] : force_sum)
      if (mean > 0 && sum > relative_threshold * mean)
        {
          ContactRecord c;
          c.i = std::size_t(key >> 32);
          c.j = std::size_t(key & 0xffffffffu);
          pairs.contacts.push_back(c);
          bearing.push_back(true);
        }
    return dem::connectivity(pairs, band, bearing);
  }

  Fabric
  fabric(const std::vector<Eigen::Vector2d> &normals)
  {
    Fabric result;
    result.n_contacts = normals.size();
    if (normals.empty())
      return result;
    for (const auto &n : normals)
      result.tensor += n * n.transpose();
    result.tensor /= double(normals.size());
    // F1 - F2 = 2 * half difference; a_c = 2 (F1 - F2).
    result.anisotropy = 4.0 * half_difference(result.tensor);
    result.direction  = major_axis(result.tensor);
    return result;
  }

  Fabric
  fabric(const Snapshot          &snapshot,
         const Band              &band,
         const std::vector<bool> &bearing)
  {
    std::vector<Eigen::Vector2d> normals;
    for (std::size_t k = 0; k < snapshot.contacts.size(); ++k)
      {
        const auto &c = snapshot.contacts[k];
        if (bearing[k] && band.contains(contact_point(snapshot, c).y()))
          normals.push_back(c.normal);
      }
    return fabric(normals);
  }

  VelocityProfile
  velocity_profile(const Snapshot &snapshot,
                   const Band     &span,
                   std::size_t     n_bins)
  {
    if (n_bins == 0 || !(span.height() > 0))
      throw std::invalid_argument("velocity_profile needs bins and a span");
    VelocityProfile profile;
    profile.y.resize(n_bins);
    profile.vx.assign(n_bins, 0.0);
    profile.weight.assign(n_bins, 0.0);
    const double width = span.height() / n_bins;
    for (std::size_t b = 0; b < n_bins; ++b)
      profile.y[b] = span.y_min + (b + 0.5) * width;
    for (std::size_t k = 0; k < snapshot.n_disks(); ++k)
      {
        const double y = snapshot.position[k].y();
        if (snapshot.is_wall[k] || !span.contains(y))
          continue;
        const std::size_t b =
          std::min(n_bins - 1, std::size_t((y - span.y_min) / width));
        const double area = pi * snapshot.radius[k] * snapshot.radius[k];
        profile.vx[b] += area * snapshot.velocity[k].x();
        profile.weight[b] += area;
      }
    for (std::size_t b = 0; b < n_bins; ++b)
      if (profile.weight[b] > 0)
        profile.vx[b] /= profile.weight[b];
    return profile;
  }

  LinearFit
  fit_line(const std::vector<double> &x,
           const std::vector<double> &y,
           const std::vector<double> &weight)
  {
    LinearFit fit;
    double    sw = 0, sx = 0, sy = 0;
    for (std::size_t k = 0; k < x.size(); ++k)
      if (weight[k] > 0)
        {
          ++fit.n_points;
          sw += weight[k];
          sx += weight[k] * x[k];
          sy += weight[k] * y[k];
        }
    if (fit.n_points < 2)
      return fit;
    const double mx = sx / sw, my = sy / sw;
    double       sxx = 0, sxy = 0, syy = 0;
    for (std::size_t k = 0; k < x.size(); ++k)
      if (weight[k] > 0)
        {
          const double dx = x[k] - mx, dy = y[k] - my;
          sxx += weight[k] * dx * dx;
          sxy += weight[k] * dx * dy;
          syy += weight[k] * dy * dy;
        }
    if (!(sxx > 0))
      {
        fit.n_points = 1; // all x equal: no line through them
        return fit;
      }
    fit.slope     = sxy / sxx;
    fit.intercept = my - fit.slope * mx;
    // SS_res = syy - sxy^2/sxx; a flat profile is fitted exactly.
    fit.r_squared = syy > 0 ? sxy * sxy / (sxx * syy) : 1.0;
    return fit;
  }

  LinearFit
  fit_profile(const VelocityProfile &profile, const Band &band)
  {
    std::vector<double> weight = profile.weight;
    for (std::size_t b = 0; b < weight.size(); ++b)
      if (!band.contains(profile.y[b]))
        weight[b] = 0;
    return fit_line(profile.y, profile.vx, weight);
  }

  BandCheck
  detect_shear_band(const VelocityProfile &profile,
                    const Band            &band,
                    const BandRule        &rule)
  {
    BandCheck       check;
    const LinearFit global  = fit_profile(profile, band);
    check.r_squared         = global.r_squared;
    const double sign       = global.slope < 0 ? -1.0 : 1.0;
    double       smallest   = std::numeric_limits<double>::infinity();
    double       largest    = -smallest;
    bool         all_fitted = rule.n_segments > 0;
    for (unsigned int s = 0; s < rule.n_segments; ++s)
      {
        const double    h = band.height() / rule.n_segments;
        const Band      part{band.y_min + s * h, band.y_min + (s + 1) * h};
        const LinearFit local = fit_profile(profile, part);
        all_fitted            = all_fitted && local.n_points >= 2;
        smallest              = std::min(smallest, sign * local.slope);
        largest               = std::max(largest, sign * local.slope);
      }
    // Without 2 bins in every segment the slope test cannot be made.
    check.slope_ratio = !all_fitted ? std::numeric_limits<double>::quiet_NaN() :
                        smallest > 0 ? largest / smallest :
                                       std::numeric_limits<double>::infinity();
    check.shear_band  = global.n_points < 2 ||
                       check.r_squared < rule.min_r_squared ||
                       (all_fitted && check.slope_ratio > rule.max_slope_ratio);
    return check;
  }

  double
  inertial_number(double shear_rate,
                  double mean_diameter,
                  double density,
                  double normal_stress)
  {
    return std::abs(shear_rate) * mean_diameter *
           std::sqrt(density / normal_stress);
  }

  double
  adhesion_index(double chi, double pressure)
  {
    return pi * chi / pressure;
  }

  CellMeasurement
  measure(const Snapshot &snapshot, const MeasurementSettings &settings)
  {
    CellMeasurement m;
    m.time             = snapshot.time;
    m.gap              = gap_between_walls(snapshot);
    m.control_volume   = control_volume(snapshot, settings.wall_exclusion);
    m.instant_stress   = stress_tensor(snapshot, m.control_volume);
    m.stress           = m.instant_stress;
    m.invariants       = invariants(m.stress);
    m.packing_fraction = packing_fraction(snapshot, m.control_volume);
    const auto bearing = force_bearing(snapshot, settings.force_threshold);
    m.connectivity     = connectivity(snapshot, m.control_volume, bearing);
    m.fabric           = fabric(snapshot, m.control_volume, bearing);
    m.profile     = velocity_profile(snapshot, m.gap, settings.n_profile_bins);
    m.profile_fit = fit_profile(m.profile, m.control_volume);
    m.inertial_number = inertial_number(m.profile_fit.slope,
                                        settings.mean_diameter,
                                        settings.density,
                                        settings.normal_stress);
    m.adhesion_index  = adhesion_index(settings.chi, m.invariants.p);
    return m;
  }

  CellMeasurement
  measure(const Snapshot            &snapshot,
          const MeasurementSettings &settings,
          const Eigen::Matrix2d     &mean_stress)
  {
    CellMeasurement m = measure(snapshot, settings);
    m.stress          = mean_stress;
    m.invariants      = invariants(mean_stress);
    m.adhesion_index  = adhesion_index(settings.chi, m.invariants.p);
    return m;
  }

  void
  StressAverage::add(const Snapshot &snapshot)
  {
    sum += stress_tensor(snapshot, control_volume(snapshot, exclusion));
    ++count;
  }

  Eigen::Matrix2d
  StressAverage::mean() const
  {
    if (count == 0)
      throw std::logic_error("StressAverage: no snapshot added");
    return sum / double(count);
  }
} // namespace cohflow::dem
