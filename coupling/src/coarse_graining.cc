#include <coupling/coarse_graining.h>
#include <dem/binary_io.h>
#include <dem/measurements.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <istream>
#include <limits>
#include <numeric>
#include <ostream>
#include <stdexcept>

namespace cohflow::coupling
{
  namespace
  {
    constexpr double      pi  = 3.14159265358979323846;
    constexpr double      nan = std::numeric_limits<double>::quiet_NaN();
    constexpr const char *checkpoint_tag =
      "cohflow coarse-graining averager v1";
    constexpr const char *end_tag = "end of coarse-graining averager";

    /// The Gaussian is cut at this many standard deviations.
    constexpr double gaussian_cut = 3;

    /// Mass of the unit Gaussian inside the cut, erf(3 / sqrt 2) = 0.9973:
    /// the cut kernel is divided by it.
    double
    gaussian_mass()
    {
      return std::erf(gaussian_cut / std::sqrt(2.0));
    }

    using F = CoarseGrainedFields;

    void
    require(bool ok, const char *field, const std::string &what)
    {
      if (!ok)
        throw std::invalid_argument(std::string("CoarseGrainingSettings.") +
                                    field + ": " + what);
    }

    /// num / den where den > 0, else NaN (no value is invented where the
    /// denominator vanishes, e.g. outside the material).
    double
    ratio(double num, double den)
    {
      return den > 0 ? num / den : nan;
    }

    /// The points of @p y (sorted) within [lo, hi], as [begin, end).
    std::pair<std::size_t, std::size_t>
    points_within(const std::vector<double> &y, double lo, double hi)
    {
      const auto begin = std::lower_bound(y.begin(), y.end(), lo);
      const auto end   = std::upper_bound(begin, y.end(), hi);
      return {begin - y.begin(), end - y.begin()};
    }

    /// u = j / rho of the snapshot at each grain's own height (zero for
    /// wall disks, which do not use it).
    std::vector<Eigen::Vector2d>
    velocity_at_grains(const dem::Snapshot &s, const Kernel &phi)
    {
      std::vector<std::size_t> grains;
      for (std::size_t i = 0; i < s.n_disks(); ++i)
        if (!s.is_wall[i])
          grains.push_back(i);
      std::sort(grains.begin(), grains.end(), [&](auto a, auto b) {
        return s.position[a].y() < s.position[b].y();
      });
      std::vector<double> heights;
      for (const auto i : grains)
        heights.push_back(s.position[i].y());

      std::vector<Eigen::Vector2d> u(s.n_disks(), Eigen::Vector2d::Zero());
      for (const auto i : grains)
        {
          const double y_i = s.position[i].y();
          const auto [lo, hi] =
            points_within(heights, y_i - phi.reach(), y_i + phi.reach());
          double          mass     = 0; // the density cancels
          Eigen::Vector2d momentum = Eigen::Vector2d::Zero();
          for (std::size_t n = lo; n < hi; ++n)
            {
              const std::size_t k = grains[n];
              const double      w =
                s.radius[k] * s.radius[k] * phi(y_i - heights[n]);
              mass += w;
              momentum += w * s.velocity[k];
            }
          u[i] = momentum / mass; // mass > 0: grain i is in its own sum
        }
      return u;
    }

    void
    check_snapshot(const dem::Snapshot &s)
    {
      if (!(s.cell_width > 0))
        throw std::invalid_argument(
          "coarse_grain: the snapshot has no periodic width");
      const std::size_t n = s.n_disks();
      if (s.position.size() != n || s.velocity.size() != n ||
          s.is_wall.size() != n)
        throw std::invalid_argument("coarse_grain: ragged snapshot arrays");
      for (const auto &c : s.contacts)
        if (c.i >= n || c.j >= n)
          throw std::invalid_argument(
            "coarse_grain: a contact refers to no disk");
    }

    /// The tensor of the fields @p xx_xy_yx_yy at point @p k.
    Eigen::Matrix2d
    tensor(const CoarseGrainedFields     &f,
           const std::array<F::Field, 4> &xx_xy_yx_yy,
           std::size_t                    k)
    {
      Eigen::Matrix2d s;
      s << f[xx_xy_yx_yy[0]][k], f[xx_xy_yx_yy[1]][k], f[xx_xy_yx_yy[2]][k],
        f[xx_xy_yx_yy[3]][k];
      return s;
    }

    Eigen::Matrix2d
    symmetric(const Eigen::Matrix2d &m)
    {
      return 0.5 * (m + m.transpose());
    }

    /// du/dy: central differences, one-sided at the ends.
    std::vector<double>
    derivative(const std::vector<double> &u, const std::vector<double> &y)
    {
      const std::size_t   n = y.size();
      std::vector<double> d(n);
      for (std::size_t k = 0; k < n; ++k)
        {
          const std::size_t lo = k > 0 ? k - 1 : 0;
          const std::size_t hi = k + 1 < n ? k + 1 : n - 1;
          d[k]                 = (u[hi] - u[lo]) / (y[hi] - y[lo]);
        }
      return d;
    }

    /// Sample standard deviation over the blocks / sqrt(blocks).
    double
    block_standard_error(const std::vector<double> &block_values)
    {
      const double n = block_values.size();
      const double mean =
        std::accumulate(block_values.begin(), block_values.end(), 0.0) / n;
      double squares = 0;
      for (const double v : block_values)
        squares += (v - mean) * (v - mean);
      return std::sqrt(squares / (n - 1) / n);
    }

    void
    write_settings(std::ostream &out, const CoarseGrainingSettings &s)
    {
      using namespace dem::binary;
      write(out, static_cast<std::uint32_t>(s.kernel));
      write(out, s.width);
      write(out, s.y_min);
      write(out, s.y_max);
      write(out, std::uint64_t(s.n_points));
      write(out, s.density);
      write(out, s.mean_diameter);
      write(out, std::uint64_t(s.snapshots_per_block));
    }

    CoarseGrainingSettings
    read_settings(std::istream &in)
    {
      using namespace dem::binary;
      CoarseGrainingSettings s;
      std::uint32_t          kernel   = 0;
      std::uint64_t          n_points = 0, per_block = 0;
      read(in, kernel);
      read(in, s.width);
      read(in, s.y_min);
      read(in, s.y_max);
      read(in, n_points);
      read(in, s.density);
      read(in, s.mean_diameter);
      read(in, per_block);
      s.kernel              = static_cast<CoarseGrainingKernel>(kernel);
      s.n_points            = n_points;
      s.snapshots_per_block = per_block;
      return s;
    }

    void
    write_fields(std::ostream &out, const CoarseGrainedFields &f)
    {
      for (const auto &values : f.values)
        dem::binary::write(out, values);
    }

    CoarseGrainedFields
    read_fields(std::istream &in, std::size_t n_points)
    {
      CoarseGrainedFields f;
      for (auto &values : f.values)
        {
          dem::binary::read(in, values);
          if (values.size() != n_points)
            throw std::runtime_error(
              "checkpoint: coarse-grained fields of another grid");
        }
      return f;
    }
  } // namespace

  // ------------------------------------------------------------ settings

  void
  CoarseGrainingSettings::validate() const
  {
    require(dem::is_named(kernel), "kernel", "not a named kernel");
    require(width > 0 && std::isfinite(width), "width", "must be > 0");
    require(std::isfinite(y_min) && std::isfinite(y_max),
            "y_min",
            "y_min and y_max must be finite");
    require(y_max > y_min, "y_max", "must exceed y_min");
    require(n_points >= 2, "n_points", "at least 2 (both ends)");
    require(density > 0 && std::isfinite(density), "density", "must be > 0");
    require(mean_diameter > 0 && std::isfinite(mean_diameter),
            "mean_diameter",
            "must be > 0");
    require(snapshots_per_block >= 1, "snapshots_per_block", "must be >= 1");
  }

  std::vector<double>
  CoarseGrainingSettings::points() const
  {
    std::vector<double> y(n_points);
    const double        spacing = (y_max - y_min) / (n_points - 1);
    for (std::size_t k = 0; k < n_points; ++k)
      y[k] = y_min + k * spacing;
    y.back() = y_max;
    return y;
  }

  bool
  CoarseGrainingSettings::operator==(const CoarseGrainingSettings &o) const
  {
    return kernel == o.kernel && width == o.width && y_min == o.y_min &&
           y_max == o.y_max && n_points == o.n_points && density == o.density &&
           mean_diameter == o.mean_diameter &&
           snapshots_per_block == o.snapshots_per_block;
  }

  // -------------------------------------------------------------- kernel

  Kernel::Kernel(CoarseGrainingKernel type, double width)
    : type_(type)
    , width_(width)
    , reach_(type == CoarseGrainingKernel::gaussian ? gaussian_cut * width :
                                                      width)
  {
    if (!dem::is_named(type) || !(width > 0))
      throw std::invalid_argument("Kernel: unknown type or width <= 0");
  }

  double
  Kernel::operator()(double x) const
  {
    if (!(std::abs(x) < reach_))
      return 0;
    const double r = std::abs(x) / width_;
    if (type_ == CoarseGrainingKernel::gaussian)
      return std::exp(-0.5 * r * r) /
             (width_ * std::sqrt(2 * pi) * gaussian_mass());
    return 1.25 / width_ * (1 + 3 * r) * std::pow(1 - r, 3);
  }

  double
  Kernel::cumulative(double x) const
  {
    if (!(std::abs(x) < reach_))
      return x < 0 ? 0 : 1;
    // The integral from 0 to |x|, so that K(-x) = 1 - K(x) to the bit.
    const double r    = std::abs(x) / width_;
    const double half = type_ == CoarseGrainingKernel::gaussian ?
                          0.5 * std::erf(r / std::sqrt(2.0)) / gaussian_mass() :
                          // (5/4) (r - 2 r^3 + 2 r^4 - 3 r^5 / 5), the integral
                          // of Lucy's polynomial 1 - 6 r^2 + 8 r^3 - 3 r^4.
                          1.25 * r * (1 + r * r * (-2 + r * (2 - 0.6 * r)));
    return x < 0 ? 0.5 - half : 0.5 + half;
  }

  double
  Kernel::segment_mean(double a, double b) const
  {
    // Below 1e-5 w the difference of cumulative() loses all but ~5e-11 of
    // phi(0), and the midpoint rule errs by phi'' (b - a)^2 / 24 < 5e-11
    // phi(0): the switch keeps both below 1e-10.
    if (std::abs(b - a) < 1e-5 * width_)
      return (*this)(0.5 * (a + b));
    return (cumulative(b) - cumulative(a)) / (b - a);
  }

  double
  Kernel::variance() const
  {
    if (type_ == CoarseGrainingKernel::lucy)
      return 2 * width_ * width_ / 21;
    // The cut removes the tails: 1 - 2 c phi_1(c) / erf(c / sqrt 2).
    const double c = gaussian_cut;
    return width_ * width_ *
           (1 - 2 * c * std::exp(-0.5 * c * c) /
                  (std::sqrt(2 * pi) * gaussian_mass()));
  }

  // -------------------------------------------------------------- fields

  CoarseGrainedFields::CoarseGrainedFields(std::size_t n_points)
  {
    for (auto &v : values)
      v.assign(n_points, 0.0);
  }

  Eigen::Matrix2d
  CoarseGrainedFields::contact_stress(std::size_t k) const
  {
    return tensor(*this, {contact_xx, contact_xy, contact_yx, contact_yy}, k);
  }

  Eigen::Matrix2d
  CoarseGrainedFields::kinetic_stress(std::size_t k) const
  {
    return tensor(*this, {kinetic_xx, kinetic_xy, kinetic_xy, kinetic_yy}, k);
  }

  CoarseGrainedFields &
  CoarseGrainedFields::operator+=(const CoarseGrainedFields &other)
  {
    if (other.n_points() != n_points())
      throw std::invalid_argument("CoarseGrainedFields: other grids");
    for (std::size_t f = 0; f < n_fields; ++f)
      for (std::size_t k = 0; k < n_points(); ++k)
        values[f][k] += other.values[f][k];
    return *this;
  }

  CoarseGrainedFields &
  CoarseGrainedFields::operator*=(double factor)
  {
    for (auto &v : values)
      for (auto &x : v)
        x *= factor;
    return *this;
  }

  CoarseGrainedFields
  coarse_grain(const dem::Snapshot &s, const CoarseGrainingSettings &settings)
  {
    check_snapshot(s);
    const Kernel        phi(settings.kernel, settings.width);
    const auto          y = settings.points();
    const double        R = phi.reach(), L = s.cell_width;
    CoarseGrainedFields f(y.size());

    const auto u = velocity_at_grains(s, phi);
    for (std::size_t i = 0; i < s.n_disks(); ++i)
      {
        if (s.is_wall[i])
          continue;
        const double          y_i  = s.position[i].y();
        const double          area = pi * s.radius[i] * s.radius[i];
        const double          m    = settings.density * area;
        const Eigen::Vector2d v    = s.velocity[i];
        const Eigen::Vector2d dv   = v - u[i];
        const auto [lo, hi]        = points_within(y, y_i - R, y_i + R);
        for (std::size_t k = lo; k < hi; ++k)
          {
            const double w = phi(y[k] - y_i) / L;
            f[F::mass_density][k] += m * w;
            f[F::solid_fraction][k] += area * w;
            f[F::momentum_x][k] += m * v.x() * w;
            f[F::momentum_y][k] += m * v.y() * w;
            f[F::kinetic_xx][k] += m * dv.x() * dv.x() * w;
            f[F::kinetic_xy][k] += m * dv.x() * dv.y() * w;
            f[F::kinetic_yy][k] += m * dv.y() * dv.y() * w;
          }
      }

    for (const auto &c : s.contacts)
      {
        if (s.is_wall[c.i] && s.is_wall[c.j])
          continue; // inside a rigid wall: no stress of the flow
        const double y_i = s.position[c.i].y(), y_j = y_i + c.branch.y();
        const Eigen::Matrix2d lf = c.branch * c.force().transpose() / L;
        const auto [lo, hi] =
          points_within(y, std::min(y_i, y_j) - R, std::max(y_i, y_j) + R);
        for (std::size_t k = lo; k < hi; ++k)
          {
            const double w = phi.segment_mean(y[k] - y_i, y[k] - y_j);
            f[F::contact_xx][k] += lf(0, 0) * w;
            f[F::contact_xy][k] += lf(0, 1) * w;
            f[F::contact_yx][k] += lf(1, 0) * w;
            f[F::contact_yy][k] += lf(1, 1) * w;
          }
      }
    return f;
  }

  // ------------------------------------------------------------- profile

  const ProfileColumn &
  CoarseGrainedProfile::column(const std::string &name) const
  {
    for (const auto &c : columns)
      if (c.name == name)
        return c;
    throw std::out_of_range("the coarse-grained profile has no column '" +
                            name + "'");
  }

  bool
  CoarseGrainedProfile::has(const std::string &name) const
  {
    return std::any_of(columns.begin(), columns.end(), [&](const auto &c) {
      return c.name == name;
    });
  }

  void
  CoarseGrainedProfile::write_csv(std::ostream &out) const
  {
    const auto precision = out.precision(12);
    const auto number    = [&](double x) {
      if (std::isnan(x))
        out << "nan";
      else
        out << x;
    };
    out << "y";
    for (const auto &c : columns)
      out << "," << c.name << "," << c.name << "_se";
    out << "\n";
    for (std::size_t k = 0; k < y.size(); ++k)
      {
        number(y[k]);
        for (const auto &c : columns)
          {
            out << ",";
            number(c.value[k]);
            out << ",";
            number(c.standard_error[k]);
          }
        out << "\n";
      }
    out.precision(precision);
  }

  CoarseGrainedProfile
  derive_profile(const CoarseGrainedFields    &fields,
                 const CoarseGrainingSettings &settings,
                 double                        adhesion_force)
  {
    CoarseGrainedProfile profile;
    profile.y           = settings.points();
    const std::size_t n = profile.y.size();
    if (fields.n_points() != n)
      throw std::invalid_argument(
        "derive_profile: fields of another number of points");

    // Adds a column of value(k) at every point and returns its values.
    const auto column = [&](const std::string &name, const auto &value) {
      std::vector<double> v(n);
      for (std::size_t k = 0; k < n; ++k)
        v[k] = value(k);
      profile.columns.push_back({name, v, std::vector<double>(n, nan)});
      return v;
    };
    const auto tensor_columns = [&](const std::string                  &name,
                                    const std::vector<Eigen::Matrix2d> &s) {
      column(name + "_xx", [&](auto k) { return s[k](0, 0); });
      column(name + "_yy", [&](auto k) { return s[k](1, 1); });
      column(name + "_xy", [&](auto k) { return s[k](0, 1); });
    };

    const auto &rho = fields[F::mass_density];
    const auto  u_x = column("u_x", [&](auto k) {
      return ratio(fields[F::momentum_x][k], rho[k]);
    });
    column("u_y",
           [&](auto k) { return ratio(fields[F::momentum_y][k], rho[k]); });
    column("solid_fraction",
           [&](auto k) { return fields[F::solid_fraction][k]; });
    column("mass_density", [&](auto k) { return rho[k]; });

    std::vector<Eigen::Matrix2d> total(n), contact(n), kinetic(n);
    for (std::size_t k = 0; k < n; ++k)
      {
        contact[k] = symmetric(fields.contact_stress(k));
        kinetic[k] = fields.kinetic_stress(k);
        total[k]   = contact[k] + kinetic[k];
      }
    tensor_columns("sigma", total);
    tensor_columns("sigma_c", contact);
    tensor_columns("sigma_k", kinetic);

    const auto p =
      column("p", [&](auto k) { return dem::invariants(total[k]).p; });
    const auto q =
      column("q", [&](auto k) { return dem::invariants(total[k]).q; });
    column("mu", [&](auto k) { return ratio(q[k], p[k]); });
    column("tau_over_sigma_yy",
           [&](auto k) { return ratio(total[k](0, 1), total[k](1, 1)); });

    const auto   shear_rate = derivative(u_x, profile.y);
    const double d          = settings.mean_diameter;
    column("shear_rate", [&](auto k) { return shear_rate[k]; });
    column("inertial_number", [&](auto k) {
      return p[k] > 0 ? std::abs(shear_rate[k]) * d /
                          std::sqrt(p[k] / settings.density) :
                        nan;
    });
    if (adhesion_force > 0)
      column("adhesion_index",
             [&](auto k) { return ratio(adhesion_force, p[k] * d); });
    return profile;
  }

  // ------------------------------------------------------------ averager

  ProfileAverager::ProfileAverager(const CoarseGrainingSettings &settings)
    : settings_((settings.validate(), settings))
    , sum_(settings.n_points)
    , block_sum_(settings.n_points)
  {}

  void
  ProfileAverager::add(const dem::Snapshot &snapshot)
  {
    const auto fields = coarse_grain(snapshot, settings_);
    sum_ += fields;
    block_sum_ += fields;
    ++n_snapshots_;
    if (++in_block_ == settings_.snapshots_per_block)
      {
        block_sum_ *= 1.0 / in_block_;
        block_means_.push_back(std::move(block_sum_));
        block_sum_ = CoarseGrainedFields(settings_.n_points);
        in_block_  = 0;
      }
  }

  CoarseGrainedFields
  ProfileAverager::mean_fields() const
  {
    if (n_snapshots_ == 0)
      throw std::logic_error("ProfileAverager: no snapshot added");
    CoarseGrainedFields mean = sum_;
    mean *= 1.0 / n_snapshots_;
    return mean;
  }

  CoarseGrainedProfile
  ProfileAverager::profile(double adhesion_force) const
  {
    auto result = derive_profile(mean_fields(), settings_, adhesion_force);
    if (n_blocks() < 2)
      return result;
    std::vector<CoarseGrainedProfile> blocks;
    for (const auto &block : block_means_)
      blocks.push_back(derive_profile(block, settings_, adhesion_force));
    std::vector<double> values(n_blocks());
    for (std::size_t c = 0; c < result.columns.size(); ++c)
      for (std::size_t k = 0; k < result.y.size(); ++k)
        {
          for (std::size_t b = 0; b < n_blocks(); ++b)
            values[b] = blocks[b].columns[c].value[k];
          result.columns[c].standard_error[k] = block_standard_error(values);
        }
    return result;
  }

  void
  ProfileAverager::save(std::ostream &out) const
  {
    using namespace dem::binary;
    write_tag(out, checkpoint_tag);
    write_settings(out, settings_);
    write(out, std::uint64_t(n_snapshots_));
    write(out, std::uint64_t(in_block_));
    write_fields(out, sum_);
    write_fields(out, block_sum_);
    write(out, std::uint64_t(block_means_.size()));
    for (const auto &block : block_means_)
      write_fields(out, block);
    write_tag(out, end_tag);
  }

  void
  ProfileAverager::load(std::istream &in)
  {
    using namespace dem::binary;
    expect_tag(in, checkpoint_tag);
    if (!(read_settings(in) == settings_))
      throw std::runtime_error("checkpoint: a coarse-graining averager with "
                               "other settings");
    std::uint64_t n_snapshots = 0, in_block = 0, n_blocks = 0;
    read(in, n_snapshots);
    read(in, in_block);
    const std::size_t n         = settings_.n_points;
    auto              sum       = read_fields(in, n);
    auto              block_sum = read_fields(in, n);
    read(in, n_blocks);
    if (in_block >= settings_.snapshots_per_block ||
        n_snapshots != n_blocks * settings_.snapshots_per_block + in_block)
      throw std::runtime_error(
        "checkpoint: inconsistent coarse-graining snapshot counts");
    std::vector<CoarseGrainedFields> blocks;
    for (std::uint64_t b = 0; b < n_blocks; ++b)
      blocks.push_back(read_fields(in, n));
    expect_tag(in, end_tag);

    n_snapshots_ = n_snapshots;
    in_block_    = in_block;
    sum_         = std::move(sum);
    block_sum_   = std::move(block_sum);
    block_means_ = std::move(blocks);
  }
} // namespace cohflow::coupling
