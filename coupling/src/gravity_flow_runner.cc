#include <coupling/gravity_flow_runner.h>
#include <coupling/output_directory.h>
#include <coupling/timing.h>
#include <dem/binary_io.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace cohflow::coupling
{
  namespace
  {
    constexpr const char *checkpoint_tag = "cohflow gravity flow run v1";
    /// A layer whose grains carry less than this (per grain, in m g d) is
    /// at rest: the relative rule cannot apply to a vanishing mean.
    constexpr double arrested_energy = 1e-10;

    void
    require(bool ok, const char *field, const std::string &what)
    {
      if (!ok)
        throw std::invalid_argument(std::string("GravityFlowRunSettings.") +
                                    field + ": " + what);
    }

    /// Mean of @p value over the records with time in [t0, t1).
    template <typename F>
    double
    window_mean(const std::vector<GravityFlowRecord> &series,
                double                                t0,
                double                                t1,
                F                                     value)
    {
      double      sum = 0;
      std::size_t n   = 0;
      for (const auto &r : series)
        if (r.time >= t0 && r.time < t1)
          {
            sum += value(r);
            ++n;
          }
      return n > 0 ? sum / n : std::numeric_limits<double>::quiet_NaN();
    }
  } // namespace

  std::string
  status_name(GravityFlowStatus status)
  {
    switch (status)
      {
        case GravityFlowStatus::flowing:
          return "flowing";
        case GravityFlowStatus::averaging:
          return "averaging";
        case GravityFlowStatus::done:
          return "steady, averaged";
        case GravityFlowStatus::unsteady:
          return "not steady";
      }
    return "unknown";
  }

  void
  GravityFlowRunSettings::validate() const
  {
    require(record_interval > 0, "record_interval", "must be > 0");
    require(steady_window >= 2 * record_interval,
            "steady_window",
            "must hold at least two records");
    require(steady_tolerance > 0, "steady_tolerance", "must be > 0");
    require(averaging_time >= record_interval,
            "averaging_time",
            "must hold at least one record");
    require(max_flow_time >= 2 * steady_window,
            "max_flow_time",
            "must hold two steady windows");
    require(checkpoint_interval >= 0, "checkpoint_interval", "must be >= 0");
    require(point_spacing > 0, "point_spacing", "must be > 0");
    coarse_graining.validate();
  }

  GravityFlowRunner::GravityFlowRunner(
    const dem::GravityFlowParameters &parameters,
    const GravityFlowRunSettings     &settings,
    CheckpointPolicy                  checkpoint)
    : parameters_(parameters)
    , settings_((settings.validate(), settings))
    , cell_(parameters)
    , checkpoint_(std::move(checkpoint))
  {
    session_start_     = Clock::now();
    session_cpu_start_ = thread_cpu_seconds();
  }

  bool
  GravityFlowRunner::resume_or_prepare(
    const std::function<void(const dem::GravityFlowCell &)> &progress)
  {
    const bool resumed = load_checkpoint();
    if (!resumed)
      cell_.prepare(progress);
    start_time_        = cell_.flow_time();
    next_checkpoint_   = start_time_ + settings_.checkpoint_interval;
    session_start_     = Clock::now();
    session_cpu_start_ = thread_cpu_seconds();
    return resumed;
  }

  double
  GravityFlowRunner::expected_end_time() const
  {
    if (std::isnan(steady_time_))
      return settings_.max_flow_time;
    return steady_time_ + settings_.averaging_time;
  }

  bool
  GravityFlowRunner::steady_rule_holds() const
  {
    const double t = cell_.flow_time(), w = settings_.steady_window;
    if (t < 2 * w)
      return false;
    const auto energy = [](const GravityFlowRecord &r) {
      return r.kinetic_energy;
    };
    const auto flux = [](const GravityFlowRecord &r) {
      return r.mean_velocity;
    };
    const double e1 = window_mean(series_, t - 2 * w, t - w, energy);
    const double e2 = window_mean(series_, t - w, t + 1e-12, energy);
    if (e1 < arrested_energy && e2 < arrested_energy)
      return true;
    const double v1  = window_mean(series_, t - 2 * w, t - w, flux);
    const double v2  = window_mean(series_, t - w, t + 1e-12, flux);
    const double tol = settings_.steady_tolerance;
    return std::abs(e2 - e1) <= tol * std::abs(e2) &&
           std::abs(v2 - v1) <= tol * std::abs(v2);
  }

  void
  GravityFlowRunner::start_averaging()
  {
    CoarseGrainingSettings cg = settings_.coarse_graining;
    cg.y_min                  = cell_.base_surface() - 1;
    cg.y_max                  = cell_.top_surface() + 2;
    cg.n_points =
      std::size_t(std::ceil((cg.y_max - cg.y_min) / settings_.point_spacing)) +
      1;
    averager_.emplace(cg);
    steady_time_ = cell_.flow_time();
    status_      = GravityFlowStatus::averaging;
  }

  void
  GravityFlowRunner::record()
  {
    ++n_records_;
    GravityFlowRecord r;
    r.time               = cell_.flow_time();
    r.mean_velocity      = cell_.mean_velocity();
    r.kinetic_energy     = cell_.kinetic_energy_per_grain();
    r.top_surface        = cell_.top_surface();
    r.mean_sweeps        = steps_since_record_ > 0 ?
                             double(sweeps_since_record_) / steps_since_record_ :
                             0.0;
    sweeps_since_record_ = steps_since_record_ = 0;
    series_.push_back(r);

    if (status_ == GravityFlowStatus::flowing)
      {
        if (steady_rule_holds())
          start_averaging();
        else if (r.time >= settings_.max_flow_time)
          status_ = GravityFlowStatus::unsteady;
      }
    else if (status_ == GravityFlowStatus::averaging)
      {
        averager_->add(cell_.snapshot());
        if (r.time >= steady_time_ + settings_.averaging_time - 1e-9)
          status_ = GravityFlowStatus::done;
      }
  }

  bool
  GravityFlowRunner::run(const GravityFlowObserver &observer)
  {
    const double interval = settings_.record_interval;
    while (status_ == GravityFlowStatus::flowing ||
           status_ == GravityFlowStatus::averaging)
      {
        cell_.advance();
        sweeps_since_record_ += cell_.last_step().sweeps;
        ++steps_since_record_;
        if (observer.after_step)
          observer.after_step();
        if (cell_.flow_time() < (n_records_ + 1) * interval - 1e-9)
          continue;
        record();
        if (observer.after_record)
          observer.after_record();
        const bool finished = status_ == GravityFlowStatus::done ||
                              status_ == GravityFlowStatus::unsteady;
        if (!finished && settings_.checkpoint_interval > 0 &&
            !checkpoint_.file.empty() && cell_.flow_time() >= next_checkpoint_)
          {
            save_checkpoint();
            next_checkpoint_ += settings_.checkpoint_interval;
          }
        if (!finished && observer.stop_requested && observer.stop_requested())
          {
            if (!checkpoint_.file.empty() && settings_.checkpoint_interval > 0)
              save_checkpoint();
            return false;
          }
      }
    return true;
  }

  CoarseGrainedProfile
  GravityFlowRunner::profile() const
  {
    if (!averager_)
      throw std::logic_error("GravityFlowRunner::profile before averaging");
    return averager_->profile(cell_.mean_adhesion_force());
  }

  double
  GravityFlowRunner::wall_seconds() const
  {
    return earlier_wall_ + seconds_since(session_start_);
  }

  double
  GravityFlowRunner::session_wall_seconds() const
  {
    return seconds_since(session_start_);
  }

  double
  GravityFlowRunner::cpu_seconds() const
  {
    return earlier_cpu_ + thread_cpu_seconds() - session_cpu_start_;
  }

  void
  GravityFlowRunner::remove_checkpoint() const
  {
    if (!checkpoint_.file.empty())
      std::filesystem::remove(checkpoint_.file);
  }

  void
  GravityFlowRunner::save_checkpoint() const
  {
    write_atomically(checkpoint_.file, [&](const std::filesystem::path &tmp) {
      // Built in memory, written by the checked write (open, write and
      // close each checked, as every output file).
      std::ostringstream out(std::ios::binary);
      dem::binary::write_tag(out, checkpoint_tag);
      dem::binary::write(out, settings_.record_interval);
      dem::binary::write(out, wall_seconds());
      dem::binary::write(out, cpu_seconds());
      cell_.save_state(out);
      dem::binary::write(out, series_);
      dem::binary::write(out, status_);
      dem::binary::write(out, steady_time_);
      dem::binary::write(out, n_records_);
      dem::binary::write(out, sweeps_since_record_);
      dem::binary::write(out, steps_since_record_);
      const bool averaging = averager_.has_value();
      dem::binary::write(out, averaging);
      if (averaging)
        {
          const auto &cg = averager_->settings();
          dem::binary::write(out, cg.y_min);
          dem::binary::write(out, cg.y_max);
          dem::binary::write(out, static_cast<std::uint64_t>(cg.n_points));
          averager_->save(out);
        }
      dem::binary::write_tag(out, "end gravity flow run");
      write_file(tmp, out.str());
    });
  }

  bool
  GravityFlowRunner::load_checkpoint()
  {
    if (checkpoint_.file.empty() || !checkpoint_.resume ||
        !std::filesystem::exists(checkpoint_.file))
      return false;
    std::ifstream in(checkpoint_.file, std::ios::binary);
    try
      {
        dem::binary::expect_tag(in, checkpoint_tag);
        double record_interval = 0;
        dem::binary::read(in, record_interval);
        if (record_interval != settings_.record_interval)
          throw std::runtime_error(
            "written with another record interval (" +
            std::to_string(record_interval) + " t0, this run " +
            std::to_string(settings_.record_interval) + ")");
        dem::binary::read(in, earlier_wall_);
        dem::binary::read(in, earlier_cpu_);
        cell_.load_state(in);
        dem::binary::read(in, series_);
        dem::binary::read(in, status_);
        dem::binary::read(in, steady_time_);
        dem::binary::read(in, n_records_);
        dem::binary::read(in, sweeps_since_record_);
        dem::binary::read(in, steps_since_record_);
        bool averaging = false;
        dem::binary::read(in, averaging);
        if (averaging)
          {
            CoarseGrainingSettings cg = settings_.coarse_graining;
            std::uint64_t          n  = 0;
            dem::binary::read(in, cg.y_min);
            dem::binary::read(in, cg.y_max);
            dem::binary::read(in, n);
            cg.n_points = n;
            averager_.emplace(cg);
            averager_->load(in);
          }
        dem::binary::expect_tag(in, "end gravity flow run");
      }
    catch (const std::exception &e)
      {
        throw OutputError("cannot resume from '" + checkpoint_.file.string() +
                          "': " + e.what());
      }
    return true;
  }
} // namespace cohflow::coupling
