#include <dem/binary_io.h>
#include <dem/gravity_flow.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "cell_building.h"

namespace cohflow::dem
{
  namespace
  {
    using namespace building;
    constexpr double pi = 3.14159265358979323846;
    /// Packing fraction assumed to place the chute's top wall above the
    /// loose sample (it falls onto it during the compaction).
    constexpr double loose_margin = 1.0;

    void
    require(bool ok, const char *field, const std::string &what)
    {
      if (!ok)
        throw std::invalid_argument(std::string("GravityFlowParameters.") +
                                    field + ": " + what);
    }


    /// The fields a resumed run must share with the one that wrote it.
    Fields
    physics_fields(const GravityFlowParameters &p)
    {
      Fields fields{{"geometry", name_of(p.geometry)},
                    {"n_particles", std::to_string(p.n_particles)},
                    {"size_ratio", exact_text(p.size_ratio)},
                    {"size_distribution", name_of(p.size_law)},
                    {"friction", exact_text(p.friction)},
                    {"seed", std::to_string(p.seed)},
                    {"width", exact_text(p.width)},
                    {"bond_number", exact_text(p.bond_number)},
                    {"base_roughness", exact_text(p.base_roughness)},
                    {"time_step", exact_text(p.time_step)}};
      if (p.geometry == GravityFlowGeometry::inclined_plane)
        fields.emplace_back("angle", exact_text(p.angle));
      else
        {
          fields.emplace_back("confining_stress",
                              exact_text(p.confining_stress));
          fields.emplace_back("top_wall_mass", exact_text(p.top_wall_mass));
        }
      if (p.initial_shear_rate > 0) // absent from runs started from rest
        fields.emplace_back("initial_shear_rate",
                            exact_text(p.initial_shear_rate));
      if (p.bond_number > 0)
        {
          fields.emplace_back("adhesion_gap_tolerance",
                              exact_text(p.adhesion_gap_tolerance));
          fields.emplace_back("adhesion_rule", name_of(p.adhesion_rule));
        }
      return fields;
    }

    // v2 adds the chute walls' bumps; v1 (flat chute walls) is still read.
    constexpr const char *checkpoint_tag = "cohflow::dem::GravityFlowCell v2";
    constexpr const char *checkpoint_tag_v1 =
      "cohflow::dem::GravityFlowCell v1";
  } // namespace

  void
  GravityFlowParameters::validate() const
  {
    require(is_named(geometry), "geometry", "not a known DEM flow scene");
    require(n_particles >= 10, "n_particles", "at least 10 particles");
    require(size_ratio >= 1, "size_ratio", "d_max / d_min must be >= 1");
    require(friction >= 0, "friction", "must be >= 0");
    require(width >= 3, "width", "must be at least 3 mean diameters");
    require(initial_packing_fraction > 0 && initial_packing_fraction <= 0.6,
            "initial_packing_fraction",
            "must be in (0, 0.6] (random addition jams above)");
    require(angle > 0 && angle < 90, "angle", "must be in (0, 90) degrees");
    require(confining_stress > 0, "confining_stress", "must be > 0");
    require(top_wall_mass > 0, "top_wall_mass", "must be > 0");
    require(bond_number >= 0, "bond_number", "must be >= 0");
    require(base_roughness >= 0, "base_roughness", "must be >= 0");
    require(initial_shear_rate >= 0 && initial_shear_rate <= 10,
            "initial_shear_rate",
            "must be in [0, 10] per t0");
    require(time_step > 0, "time_step", "must be > 0");
    require(tolerance > 0, "tolerance", "must be > 0");
    require(max_sweeps >= 1, "max_sweeps", "must be >= 1");
    require(relaxation > 0 && relaxation < 2,
            "relaxation",
            "must be in (0, 2)");
    require(neighbour_margin > contact_alert && contact_alert >= 0,
            "neighbour_margin",
            "must exceed contact_alert >= 0");
    require(adhesion_gap_tolerance >= 0 &&
              adhesion_gap_tolerance < contact_alert,
            "adhesion_gap_tolerance",
            "must be in [0, contact_alert) (pairs beyond the alert distance "
            "leave the contact problem and lose their bond)");
    require(settling_time_step > 0, "settling_time_step", "must be > 0");
    require(settling_tolerance > 0, "settling_tolerance", "must be > 0");
    require(settling_max_sweeps >= 1, "settling_max_sweeps", "must be >= 1");
    require(settling_overlap_recovery >= 0 && settling_overlap_recovery <= 1,
            "settling_overlap_recovery",
            "must be in [0, 1]");
    require(settling_speed > 0, "settling_speed", "must be > 0");
    require(settling_max_speed > settling_speed,
            "settling_max_speed",
            "must exceed settling_speed");
    require(settling_max_time > 0, "settling_max_time", "must be > 0");
  }

  GravityFlowCell::GravityFlowCell(const GravityFlowParameters &parameters)
    : parameters_((parameters.validate(), parameters))
    , engine_(solver_settings(parameters, parameters.width))
    , rng_(parameters.seed)
    , width_(parameters.width)
  {}

  void
  GravityFlowCell::generate_sample()
  {
    const auto psd =
      unit_mean_distribution(parameters_.size_ratio, parameters_.size_law);
    const auto diameters = psd.sample(parameters_.n_particles, rng_);
    particle_area_       = 0;
    for (const double d : diameters)
      particle_area_ += 0.25 * pi * d * d;
    const double loose_height =
      particle_area_ / (parameters_.initial_packing_fraction * width_);
    // The chute's walls carry bumps (rough_chute_walls()): the sample
    // starts above them.
    const bool bumps  = is_chute() && parameters_.base_roughness > 0;
    RoughWall  bottom = rough_wall(width_), upper = bottom;
    if (bumps)
      {
        bottom_bump_ = add_bumps(bottom, +1, psd);
        top_bump_    = add_bumps(upper, -1, psd);
      }
    const double clearance = bumps ? psd.d_max : 0.0;
    const auto   disks     = random_sample(diameters,
                                     width_,
                                     wall_radius + clearance,
                                     loose_height,
                                     psd.d_max,
                                     rng_);

    double top = 0;
    for (const auto &d : disks)
      {
        engine_.add_disk({d.x, d.y}, d.r, 1.0);
        top = std::max(top, d.y + d.r);
      }
    const double mass    = parameters_.top_wall_mass * width_; // rho L d
    const double inertia = mass * width_ * width_ / 12;
    base_                = engine_.add_cluster(
      {0.5 * width_, 0.0}, bottom.offsets, bottom.radii, mass, inertia);
    for (const Dof dof : {Dof::x, Dof::y, Dof::rotation})
      engine_.impose_velocity(base_, dof, 0.0);
    if (is_chute())
      {
        top_wall_ =
          engine_.add_cluster({0.5 * width_,
                               top + wall_radius + loose_margin + clearance},
                              upper.offsets,
                              upper.radii,
                              mass,
                              inertia);
        engine_.impose_velocity(top_wall_, Dof::x, 0.0);
        engine_.impose_velocity(top_wall_, Dof::rotation, 0.0);
        engine_.set_external_force(
          top_wall_, {0.0, -parameters_.confining_stress * width_}, 0.0);
      }
  }

  /// Glues onto @p wall one bump per mean diameter along it: a disk of the
  /// grains' size distribution at a random x, centred on the row's surface
  /// on the side @p side (+1 up, -1 down), so that it stands out by its
  /// radius. A row of equal disks lets a layer slip; the bumps make a
  /// rough wall of the grains' own scale. Returns the bumps' mean radius.
  double
  GravityFlowCell::add_bumps(RoughWall              &wall,
                             double                  side,
                             const SizeDistribution &psd)
  {
    const int n   = std::max(1, int(std::lround(width_)));
    double    sum = 0;
    for (int k = 0; k < n; ++k)
      {
        const double r = 0.5 * psd.sample(rng_);
        const double x = (k + uniform(rng_)) * width_ / n - 0.5 * width_;
        wall.offsets.emplace_back(x, side * wall_radius);
        wall.radii.push_back(r);
        sum += r;
      }
    return sum / n;
  }

  /// Caps the falling speeds (the preparation device of the parameters)
  /// and says whether the cell is calm: the fastest grain (plane) or the
  /// top wall (chute) slower than the settling speed.
  bool
  GravityFlowCell::settling_step_calm()
  {
    const double cap = parameters_.settling_max_speed;
    if (is_chute())
      {
        const Eigen::Vector2d v = engine_.velocity(top_wall_);
        if (v.y() < -cap)
          engine_.set_velocity(top_wall_, {v.x(), -cap}, 0.0);
        return std::abs(engine_.velocity(top_wall_).y()) <
               parameters_.settling_speed;
      }
    double fastest = 0;
    for (std::size_t b = 0; b < parameters_.n_particles; ++b)
      {
        const Eigen::Vector2d v     = engine_.velocity(b);
        const double          speed = v.norm();
        if (speed > cap)
          engine_.set_velocity(b, v * (cap / speed), 0.0);
        fastest = std::max(fastest, std::min(speed, cap));
      }
    return fastest < parameters_.settling_speed;
  }

  void
  GravityFlowCell::settle(
    const std::function<void(const GravityFlowCell &)> &progress)
  {
    auto &s            = engine_.settings();
    s.time_step        = parameters_.settling_time_step;
    s.tolerance        = parameters_.settling_tolerance;
    s.max_sweeps       = parameters_.settling_max_sweeps;
    s.overlap_recovery = parameters_.settling_overlap_recovery;
    if (!is_chute())
      engine_.enable_gravity({0.0, -1.0});
    double calm = 0, next_report = 1;
    while (engine_.time() < parameters_.settling_max_time)
      {
        engine_.step();
        calm = settling_step_calm() ? calm + s.time_step : 0;
        if (calm >= 1.0)
          break;
        if (progress && engine_.time() >= next_report)
          {
            progress(*this);
            next_report += 1;
          }
      }
    settling_time_    = engine_.time();
    settling_summary_ = engine_.summary();
    engine_.reset_summary();
  }

  Eigen::Vector2d
  GravityFlowCell::gravity() const
  {
    if (is_chute())
      return {1.0, 0.0};
    const double theta = parameters_.angle * pi / 180;
    return {std::sin(theta), -std::cos(theta)};
  }

  void
  GravityFlowCell::freeze_base_layer()
  {
    frozen_.assign(parameters_.n_particles, 0);
    if (is_chute() || parameters_.base_roughness <= 0)
      return;
    const double level =
      engine_.position(base_).y() + wall_radius + parameters_.base_roughness;
    for (std::size_t b = 0; b < parameters_.n_particles; ++b)
      if (engine_.position(b).y() < level)
        {
          frozen_[b] = 1;
          for (const Dof dof : {Dof::x, Dof::y, Dof::rotation})
            engine_.impose_velocity(b, dof, 0.0);
          particle_area_ -= engine_.mass(b); // rho = 1
        }
  }

  void
  GravityFlowCell::start_flow()
  {
    engine_.settings() = solver_settings(parameters_, width_);
    engine_.enable_gravity(gravity());
    if (parameters_.bond_number > 0)
      engine_.enable_adhesion(chi(),
                              parameters_.adhesion_gap_tolerance,
                              parameters_.adhesion_rule);
    // From rest, or sheared at the initial rate: the settled packing's
    // residual motion is dropped.
    const double rate = parameters_.initial_shear_rate;
    const double z0 = base_surface(), z1 = top_surface();
    for (std::size_t b = 0; b < parameters_.n_particles; ++b)
      if (!frozen_[b])
        {
          const double z = engine_.position(b).y() - z0;
          const double along =
            is_chute() ? std::min(z, z1 - z0 - z) : z; // from the wall
          engine_.set_velocity(b, {rate * std::max(along, 0.0), 0.0}, 0.0);
        }
  }

  void
  GravityFlowCell::prepare(
    const std::function<void(const GravityFlowCell &)> &progress)
  {
    if (prepared_)
      throw std::logic_error("GravityFlowCell::prepare called twice");
    generate_sample();
    settle(progress);
    freeze_base_layer();
    start_flow();
    prepared_ = true;
  }

  void
  GravityFlowCell::advance()
  {
    if (!prepared_)
      throw std::logic_error(
        "GravityFlowCell: prepare() or load_state() first");
    engine_.step();
  }

  double
  GravityFlowCell::base_surface() const
  {
    const double roughness =
      is_chute() ? bottom_bump_ : parameters_.base_roughness;
    return engine_.position(base_).y() + wall_radius + roughness;
  }

  std::size_t
  GravityFlowCell::n_free_grains() const
  {
    return parameters_.n_particles -
           std::count(frozen_.begin(), frozen_.end(), std::uint8_t(1));
  }

  Snapshot
  GravityFlowCell::snapshot() const
  {
    Snapshot s = engine_.snapshot();
    for (std::size_t b = 0; b < frozen_.size(); ++b)
      if (frozen_[b])
        s.is_wall[b] = true; // grain b is disk b (grains precede walls)
    return s;
  }

  double
  GravityFlowCell::top_surface() const
  {
    if (is_chute())
      return engine_.position(top_wall_).y() - wall_radius - top_bump_;
    double     top = base_surface();
    const auto s   = engine_.snapshot();
    for (std::size_t b = 0; b < parameters_.n_particles; ++b)
      top = std::max(top, s.position[b].y() + s.radius[b]);
    return top;
  }

  double
  GravityFlowCell::mean_velocity() const
  {
    double momentum = 0, mass = 0;
    for (std::size_t b = 0; b < parameters_.n_particles; ++b)
      if (!frozen_[b])
        {
          momentum += engine_.mass(b) * engine_.velocity(b).x();
          mass += engine_.mass(b);
        }
    return momentum / mass;
  }

  double
  GravityFlowCell::kinetic_energy_per_grain() const
  {
    double energy = 0;
    for (std::size_t b = 0; b < parameters_.n_particles; ++b)
      if (!frozen_[b])
        energy += 0.5 * engine_.mass(b) * engine_.velocity(b).squaredNorm();
    // m g d of a mean free grain (rho = g = d = 1).
    const double n               = double(n_free_grains());
    const double mean_grain_mass = particle_area_ / n;
    return energy / n / mean_grain_mass;
  }

  std::vector<std::string>
  GravityFlowCell::active_effects() const
  {
    auto               effects = engine_.active_effects();
    std::ostringstream s;
    s << "base: rough (" << 2 * wall_radius << "-diameter glued disks), fixed";
    effects.push_back(s.str());
    s.str("");
    if (is_chute() && bottom_bump_ > 0)
      s << "walls carry a bump of the grains' sizes per mean diameter "
           "(mean radius "
        << bottom_bump_ << ", " << top_bump_ << "); ";
    if (is_chute())
      s << "top wall: rough, y force-driven under sigma_c L = "
        << parameters_.confining_stress * width_ << ", mass "
        << parameters_.top_wall_mass * width_ << ", x and rotation fixed";
    else
      s << "free surface; slope " << parameters_.angle << " degrees; "
        << parameters_.n_particles - n_free_grains()
        << " grains frozen into the base (its roughness: "
        << parameters_.base_roughness << " d)";
    if (parameters_.initial_shear_rate > 0)
      s << "; started sheared at " << parameters_.initial_shear_rate
        << " per t0";
    effects.push_back(s.str());
    return effects;
  }

  void
  GravityFlowCell::save_state(std::ostream &out) const
  {
    if (!prepared_)
      throw std::logic_error("GravityFlowCell::save_state before prepare()");
    binary::write_tag(out, checkpoint_tag);
    write_fields(out, physics_fields(parameters_));
    std::ostringstream rng_text;
    rng_text << rng_;
    binary::write(out, rng_text.str());
    for (const double v :
         {width_, particle_area_, settling_time_, bottom_bump_, top_bump_})
      binary::write(out, v);
    binary::write(out, base_);
    binary::write(out, top_wall_);
    binary::write_struct(out, settling_summary_);
    binary::write(out, frozen_);
    engine_.save_state(out);
    binary::write_tag(out, "end GravityFlowCell");
    if (!out)
      throw std::runtime_error("checkpoint: write failed");
  }

  void
  GravityFlowCell::load_state(std::istream &in)
  {
    const bool v1 =
      binary::expect_tag_among(in, {checkpoint_tag, checkpoint_tag_v1}) == 1;
    const Fields saved = read_fields(in), now = physics_fields(parameters_);
    // (no structured binding: C++17 lambdas cannot capture one)
    for (const auto &field : now)
      {
        const auto it =
          std::find_if(saved.begin(), saved.end(), [&](const auto &f) {
            return f.first == field.first;
          });
        if (it == saved.end() || it->second != field.second)
          throw std::runtime_error(
            "checkpoint was written with a different " + field.first + " (" +
            (it == saved.end() ? std::string("absent") : it->second) +
            ", this run " + field.second + ")");
      }
    std::string rng_text;
    binary::read(in, rng_text);
    std::istringstream(rng_text) >> rng_;
    for (double *v : {&width_, &particle_area_, &settling_time_})
      binary::read(in, *v);
    if (!v1)
      for (double *v : {&bottom_bump_, &top_bump_})
        binary::read(in, *v);
    binary::read(in, base_);
    binary::read(in, top_wall_);
    binary::read_struct(in, settling_summary_);
    binary::read(in, frozen_);
    engine_.load_state(in);
    binary::expect_tag(in, "end GravityFlowCell");
    use_solver_controls(engine_, parameters_);
    prepared_ = true;
  }
} // namespace cohflow::dem
