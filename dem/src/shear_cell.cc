#include <dem/binary_io.h>
#include <dem/shear_cell.h>
#include <dem/size_distribution.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "cell_building.h"

namespace cohflow::dem
{
  namespace
  {
    using namespace building;
    constexpr double pi = 3.14159265358979323846;
    /// Packing fraction assumed to size the periodic width.
    constexpr double dense_packing_fraction = 0.8;

    void
    require(bool ok, const char *field, const std::string &what)
    {
      if (!ok)
        throw std::invalid_argument(std::string("ShearCellParameters.") +
                                    field + ": " + what);
    }

  } // namespace

  void
  ShearCellParameters::validate() const
  {
    require(n_particles >= 10, "n_particles", "at least 10 particles");
    require(size_ratio >= 1, "size_ratio", "d_max / d_min must be >= 1");
    require(friction >= 0, "friction", "must be >= 0");
    require(width_over_height > 0, "width_over_height", "must be > 0");
    require(initial_packing_fraction > 0 && initial_packing_fraction <= 0.6,
            "initial_packing_fraction",
            "must be in (0, 0.6] (random addition jams above)");
    require(inertial_number > 0, "inertial_number", "must be > 0");
    require(adhesion_index >= 0, "adhesion_index", "must be >= 0");
    require(top_wall_mass > 0, "top_wall_mass", "must be > 0");
    require(time_step > 0, "time_step", "must be > 0");
    require(time_step * inertial_number < 0.01,
            "time_step",
            "strain per step time_step * I must be < 0.01");
    require(tolerance > 0, "tolerance", "must be > 0");
    require(max_sweeps >= 1, "max_sweeps", "must be >= 1");
    require(relaxation > 0 && relaxation < 2,
            "relaxation",
            "must be in (0, 2)");
    require(contact_alert >= 0, "contact_alert", "must be >= 0");
    require(neighbour_margin > contact_alert,
            "neighbour_margin",
            "must exceed contact_alert");
    require(adhesion_gap_tolerance >= 0,
            "adhesion_gap_tolerance",
            "must be >= 0");
    require(adhesion_gap_tolerance < contact_alert,
            "adhesion_gap_tolerance",
            "must be below contact_alert (pairs beyond the alert distance "
            "leave the contact problem and lose their bond)");
    require(compaction_time_step > 0, "compaction_time_step", "must be > 0");
    require(compaction_tolerance > 0, "compaction_tolerance", "must be > 0");
    require(compaction_max_sweeps >= 1,
            "compaction_max_sweeps",
            "must be >= 1");
    require(compaction_wall_speed > 0, "compaction_wall_speed", "must be > 0");
    require(compaction_overlap_recovery >= 0 &&
              compaction_overlap_recovery <= 1,
            "compaction_overlap_recovery",
            "must be in [0, 1]");
    require(compaction_max_wall_speed > compaction_wall_speed,
            "compaction_max_wall_speed",
            "must exceed compaction_wall_speed");
    require(compaction_max_time > 0, "compaction_max_time", "must be > 0");
    require(shear_strain >= 0, "shear_strain", "must be >= 0");
    require(record_interval > 0, "record_interval", "must be > 0");
  }

  ShearCell::ShearCell(const ShearCellParameters &parameters)
    : parameters_((parameters.validate(), parameters))
    , engine_(solver_settings(parameters, 0))
    , rng_(parameters.seed)
  {}

  // ------------------------------------------------------------- sample

  void
  ShearCell::generate_sample()
  {
    const auto psd =
      unit_mean_distribution(parameters_.size_ratio, parameters_.size_law);
    const auto diameters = psd.sample(parameters_.n_particles, rng_);
    particle_area_       = 0;
    for (const double d : diameters)
      particle_area_ += 0.25 * pi * d * d;
    width_ = std::sqrt(particle_area_ / dense_packing_fraction *
                       parameters_.width_over_height);

    const double loose_height =
      particle_area_ / (parameters_.initial_packing_fraction * width_);
    const auto disks = random_sample(
      diameters, width_, wall_radius, loose_height, psd.d_max, rng_);
    engine_.settings() = solver_settings(parameters_, width_);
    double top         = 0;
    for (const auto &d : disks)
      {
        engine_.add_disk({d.x, d.y}, d.r, 1.0);
        top = std::max(top, d.y + d.r);
      }
    add_walls(0.0, top + wall_radius);
  }

  void
  ShearCell::add_walls(double bottom_y, double top_y)
  {
    const auto [offsets, radii] = rough_wall(width_);
    const double mass           = top_wall_mass();
    const double inertia        = mass * width_ * width_ / 12;

    bottom_wall_ = engine_.add_cluster(
      {0.5 * width_, bottom_y}, offsets, radii, mass, inertia);
    for (const Dof dof : {Dof::x, Dof::y, Dof::rotation})
      engine_.impose_velocity(bottom_wall_, dof, 0.0);

    top_wall_ =
      engine_.add_cluster({0.5 * width_, top_y}, offsets, radii, mass, inertia);
    engine_.impose_velocity(top_wall_, Dof::x, 0.0);
    engine_.impose_velocity(top_wall_, Dof::rotation, 0.0);
    engine_.set_external_force(top_wall_, {0.0, -width_}, 0.0); // sigma_n L
  }

  double
  ShearCell::top_wall_mass() const
  {
    return parameters_.top_wall_mass * width_; // rho L d with rho = d = 1
  }

  // ---------------------------------------------------------- compaction

  void
  ShearCell::cap_top_wall_speed()
  {
    const Eigen::Vector2d v   = engine_.velocity(top_wall_);
    const double          cap = parameters_.compaction_max_wall_speed;
    if (v.y() < -cap)
      engine_.set_velocity(top_wall_, {v.x(), -cap}, 0.0);
  }

  void
  ShearCell::compact(const Observer &progress)
  {
    auto &s            = engine_.settings();
    s.time_step        = parameters_.compaction_time_step;
    s.tolerance        = parameters_.compaction_tolerance;
    s.max_sweeps       = parameters_.compaction_max_sweeps;
    s.overlap_recovery = parameters_.compaction_overlap_recovery;
    double calm = 0, next_report = 1;
    while (engine_.time() < parameters_.compaction_max_time)
      {
        engine_.step();
        cap_top_wall_speed();
        const bool wall_calm = std::abs(engine_.velocity(top_wall_).y()) <
                               parameters_.compaction_wall_speed;
        calm = wall_calm ? calm + s.time_step : 0;
        if (calm >= 1.0)
          break;
        if (progress && engine_.time() >= next_report)
          {
            progress(*this);
            next_report += 1;
          }
      }
    compaction_time_    = engine_.time();
    compaction_summary_ = engine_.summary();
    engine_.reset_summary();
  }

  void
  ShearCell::start_shear()
  {
    engine_.settings() = solver_settings(parameters_, width_);
    if (parameters_.adhesion_index > 0 ||
        parameters_.cohesive_path_without_adhesion)
      engine_.enable_adhesion(chi(),
                              parameters_.adhesion_gap_tolerance,
                              parameters_.adhesion_rule);

    const double h = height(), y0 = bottom_surface();
    wall_velocity_ = parameters_.inertial_number * h;
    engine_.impose_velocity(top_wall_, Dof::x, wall_velocity_);
    // Linear profile (and the matching mean-flow spin -gammadot/2), so that
    // momentum need not diffuse across the cell from rest.
    const double shear_rate = wall_velocity_ / h;
    for (std::size_t b = 0; b < parameters_.n_particles; ++b)
      {
        const double y = engine_.position(b).y();
        const double s = std::clamp((y - y0) / h, 0.0, 1.0);
        engine_.set_velocity(b,
                             {wall_velocity_ * s, engine_.velocity(b).y()},
                             -0.5 * shear_rate);
      }
    strain_    = 0;
    n_records_ = 0;
  }

  void
  ShearCell::prepare(const Observer &progress)
  {
    if (prepared_)
      throw std::logic_error("ShearCell::prepare called twice");
    generate_sample();
    compact(progress);
    start_shear();
    prepared_ = true;
  }

  // ---------------------------------------------------------------- shear

  void
  ShearCell::advance()
  {
    if (!prepared_)
      throw std::logic_error("ShearCell: prepare() or load_state() first");
    engine_.step();
    strain_ += wall_velocity_ * engine_.settings().time_step / height();
  }

  void
  ShearCell::run_until(double          strain,
                       const Observer &on_record,
                       const Observer &on_step)
  {
    const double interval = parameters_.record_interval;
    while (strain_ < strain)
      {
        advance();
        if (on_step)
          on_step(*this);
        if (strain_ >= (n_records_ + 1) * interval)
          {
            ++n_records_;
            if (on_record)
              on_record(*this);
          }
      }
  }

  // --------------------------------------------------------------- state

  double
  ShearCell::bottom_surface() const
  {
    return engine_.position(bottom_wall_).y() + wall_radius;
  }

  double
  ShearCell::top_surface() const
  {
    return engine_.position(top_wall_).y() - wall_radius;
  }

  double
  ShearCell::height() const
  {
    return top_surface() - bottom_surface();
  }

  double
  ShearCell::bulk_packing_fraction() const
  {
    return particle_area_ / (width_ * height());
  }

  double
  ShearCell::d_min() const
  {
    return unit_mean_distribution(parameters_.size_ratio, parameters_.size_law)
      .d_min;
  }

  std::vector<std::string>
  ShearCell::active_effects() const
  {
    auto               effects = engine_.active_effects();
    std::ostringstream s;
    s << "bottom wall: rough (" << 2 * wall_radius
      << "-diameter glued disks), fixed";
    effects.push_back(s.str());
    s.str("");
    s << "top wall: rough, y force-driven under sigma_n L = " << width_
      << ", mass " << top_wall_mass() << " (" << parameters_.top_wall_mass
      << " rho L d), x velocity imposed " << wall_velocity_
      << ", rotation fixed";
    effects.push_back(s.str());
    effects.push_back("gravity: off");
    return effects;
  }

  // ----------------------------------------------------------- checkpoint

  namespace
  {
    // v3 stores the physics a resumed run must share as named text fields
    // (a field added later does not invalidate older checkpoints); v2 stored
    // ShearCellParameters as raw bytes, of which only a leading block is
    // read back (V2Head, the layout of 64812a7).
    const char *const checkpoint_tag    = "cohflow::dem::ShearCell v3";
    const char *const checkpoint_tag_v2 = "cohflow::dem::ShearCell v2";

    struct V2Head
    {
      unsigned int  n_particles;
      double        size_ratio, friction;
      std::uint64_t seed;
      double        width_over_height, initial_packing_fraction;
      double        inertial_number, adhesion_index, top_wall_mass, time_step;
    };


    /// The fields a resumed run must share with the one that wrote the
    /// checkpoint, exactly (%.17g round-trips a double).
    Fields
    physics_fields(const ShearCellParameters &p)
    {
      const auto text = exact_text;
      Fields     fields{{"n_particles", std::to_string(p.n_particles)},
                    {"size_ratio", text(p.size_ratio)},
                    {"size_distribution", name_of(p.size_law)},
                    {"friction", text(p.friction)},
                    {"seed", std::to_string(p.seed)},
                    {"inertial_number", text(p.inertial_number)},
                    {"adhesion_index", text(p.adhesion_index)},
                    {"top_wall_mass", text(p.top_wall_mass)},
                    {"time_step", text(p.time_step)},
                    {"width_over_height", text(p.width_over_height)}};
      // The adhesion law is physics only where adhesion acts: a cohesionless
      // checkpoint resumes under any rule.
      if (p.adhesion_index > 0 || p.cohesive_path_without_adhesion)
        {
          fields.emplace_back("adhesion_gap_tolerance",
                              text(p.adhesion_gap_tolerance));
          fields.emplace_back("adhesion_rule", name_of(p.adhesion_rule));
        }
      return fields;
    }

    /// What a checkpoint that predates a field ran with: the behaviour of
    /// the code before the field existed (not today's default).
    ShearCellParameters
    parameters_before_fields_existed()
    {
      ShearCellParameters p;
      p.size_law               = SizeDistribution::Law::uniform_area;
      p.adhesion_gap_tolerance = 1e-4;
      p.adhesion_rule          = adhesion_rule_before_rules_existed;
      return p;
    }

    /// A field the checkpoint predates must have its old value here.
    void
    check_same_physics(const ShearCellParameters &now, const Fields &saved)
    {
      // The same fields as now (adhesion on or off), at their old values.
      ShearCellParameters before = parameters_before_fields_existed();
      before.adhesion_index      = now.adhesion_index;
      before.cohesive_path_without_adhesion =
        now.cohesive_path_without_adhesion;
      const Fields defaults = physics_fields(before);
      const Fields current  = physics_fields(now);
      for (std::size_t f = 0; f < current.size(); ++f)
        {
          // (references, not a structured binding: C++17 lambdas cannot
          // capture one)
          const std::string &name  = current[f].first;
          const std::string &value = current[f].second;
          const auto         it =
            std::find_if(saved.begin(), saved.end(), [&](const auto &s) {
              return s.first == name;
            });
          const std::string &there =
            it != saved.end() ? it->second : defaults[f].second;
          if (value != there)
            throw std::runtime_error(
              "checkpoint was written with a different " + name + " (" + there +
              (it == saved.end() ? ", before the field existed" : "") +
              ", this run " + value + ")");
        }
    }

    Fields
    read_v2_fields(std::istream &in)
    {
      std::uint32_t size = 0;
      binary::read(in, size);
      if (size < sizeof(V2Head) || size > 4096)
        throw std::runtime_error("checkpoint: implausible v2 header");
      std::vector<char> bytes(size);
      in.read(bytes.data(), size);
      if (!in)
        throw std::runtime_error("checkpoint: unexpected end of data");
      V2Head head;
      std::memcpy(&head, bytes.data(), sizeof head);
      ShearCellParameters p = parameters_before_fields_existed();
      p.n_particles         = head.n_particles;
      p.size_ratio          = head.size_ratio;
      p.friction            = head.friction;
      p.seed                = head.seed;
      p.width_over_height   = head.width_over_height;
      p.inertial_number     = head.inertial_number;
      p.adhesion_index      = head.adhesion_index;
      p.top_wall_mass       = head.top_wall_mass;
      p.time_step           = head.time_step;
      return physics_fields(p);
    }

  } // namespace

  void
  ShearCell::save_state(std::ostream &out) const
  {
    if (!prepared_)
      throw std::logic_error("ShearCell::save_state before prepare()");
    binary::write_tag(out, checkpoint_tag);
    write_fields(out, physics_fields(parameters_));
    std::ostringstream rng_text;
    rng_text << rng_;
    binary::write(out, rng_text.str());
    for (const double v :
         {width_, particle_area_, wall_velocity_, strain_, compaction_time_})
      binary::write(out, v);
    binary::write(out, bottom_wall_);
    binary::write(out, top_wall_);
    binary::write(out, n_records_);
    binary::write_struct(out, compaction_summary_);
    engine_.save_state(out);
    binary::write_tag(out, "end ShearCell");
    if (!out)
      throw std::runtime_error("checkpoint: write failed");
  }

  void
  ShearCell::load_state(std::istream &in)
  {
    const bool v2 =
      binary::expect_tag_among(in, {checkpoint_tag, checkpoint_tag_v2}) == 1;
    check_same_physics(parameters_, v2 ? read_v2_fields(in) : read_fields(in));
    std::string rng_text;
    binary::read(in, rng_text);
    std::istringstream(rng_text) >> rng_;
    for (double *v : {&width_,
                      &particle_area_,
                      &wall_velocity_,
                      &strain_,
                      &compaction_time_})
      binary::read(in, *v);
    binary::read(in, bottom_wall_);
    binary::read(in, top_wall_);
    binary::read(in, n_records_);
    binary::read_struct(in, compaction_summary_);
    engine_.load_state(in);
    binary::expect_tag(in, "end ShearCell");
    use_solver_controls(engine_, parameters_);
    prepared_ = true;
  }
} // namespace cohflow::dem
