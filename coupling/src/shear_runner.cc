#include <coupling/output_directory.h>
#include <coupling/shear_runner.h>
#include <coupling/timing.h>
#include <dem/binary_io.h>

#include <algorithm>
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
    // v2: the run's identity (seed, I, eta), its time so far, the cell,
    // the records, the caller's extra state as one byte string. Read also:
    // the layouts of `cohflow shear` (cell, records, snapshot times) and
    // of a campaign cell (v2 without the extra state) before they were one.
    constexpr const char *checkpoint_tag      = "cohflow shear run v2";
    constexpr const char *legacy_shear_tag    = "cohflow shear checkpoint v1";
    constexpr const char *legacy_campaign_tag = "cohflow campaign cell v1";
    constexpr std::size_t current_layout      = 0;
    constexpr std::size_t legacy_shear_layout = 1;

    /// The first strain after @p strain at which a checkpoint is due.
    double
    next_checkpoint_after(double strain, double interval)
    {
      return (std::floor(strain / interval + 1e-9) + 1) * interval;
    }
  } // namespace


  std::size_t
  profile_bins_for(std::size_t bins, double estimated_height)
  {
    if (bins > 0)
      return bins;
    return std::max<std::size_t>(4, std::lround(estimated_height));
  }


  void
  use_measured_adhesion_index(ShearSummary &summary, double chi)
  {
    dem::SeriesStatistics eta = summary["p"];
    const double          p   = eta.mean;
    eta.mean                  = dem::adhesion_index(chi, p);
    eta.std                   = eta.mean * eta.std / p;
    eta.standard_error        = eta.mean * eta.standard_error / p;
    // Without adhesion eta is exactly 0: nothing left to converge.
    eta.error_converged = eta.error_converged || chi == 0;
    for (auto &q : summary.quantities)
      if (q.name == "adhesion_index")
        q.stats = eta;
  }


  ShearRunner::ShearRunner(const dem::ShearCellParameters &parameters,
                           const dem::MeasurementSettings &base_settings,
                           std::size_t                     profile_bins,
                           CheckpointPolicy                checkpoint,
                           CheckpointExtra                 extra)
    : parameters(parameters)
    , cell_(parameters)
    , settings_(ShearRecorder::settings_for(cell_, base_settings, profile_bins))
    , recorder(settings_, parameters.record_interval)
    , checkpoint(std::move(checkpoint))
    , extra(std::move(extra))
  {}


  bool
  ShearRunner::keeps_checkpoints() const
  {
    return !checkpoint.file.empty() && checkpoint.interval > 0;
  }


  bool
  ShearRunner::resume_or_prepare(const dem::ShearCell::Observer &progress)
  {
    const bool resumed = load_checkpoint();
    if (!resumed)
      cell_.prepare(progress);
    start_session();
    return resumed;
  }


  void
  ShearRunner::start_session()
  {
    start_strain = cell_.strain();
    next_checkpoint =
      keeps_checkpoints() ?
        next_checkpoint_after(start_strain, checkpoint.interval) :
        1e300;
    recorder.start(cell_);
    session_start     = Clock::now();
    session_cpu_start = thread_cpu_seconds();
  }


  bool
  ShearRunner::shear(const ShearObserver &observer)
  {
    while (cell_.strain() < parameters.shear_strain)
      {
        cell_.advance();
        const dem::Snapshot snapshot = cell_.snapshot();
        if (observer.after_step)
          observer.after_step(snapshot);
        if (!recorder.after_step(cell_, snapshot))
          continue;
        if (observer.after_record)
          observer.after_record();
        const bool checkpoint_due = cell_.strain() >= next_checkpoint;
        if (checkpoint_due)
          {
            save_checkpoint();
            next_checkpoint += checkpoint.interval;
          }
        const bool unfinished = cell_.strain() < parameters.shear_strain;
        if (unfinished && observer.stop_requested && observer.stop_requested())
          {
            if (keeps_checkpoints() && !checkpoint_due)
              save_checkpoint();
            return false;
          }
      }
    return true;
  }


  ShearSummary
  ShearRunner::summary(const SummaryRules &rules) const
  {
    ShearSummary s = summarize(recorder.series(), rules);
    use_measured_adhesion_index(s, settings_.chi);
    return s;
  }


  void
  ShearRunner::remove_checkpoint() const
  {
    if (!checkpoint.file.empty())
      std::filesystem::remove(checkpoint.file);
  }


  double
  ShearRunner::session_wall_seconds() const
  {
    return seconds_since(session_start);
  }


  double
  ShearRunner::session_cpu_seconds() const
  {
    return thread_cpu_seconds() - session_cpu_start;
  }


  void
  ShearRunner::save_checkpoint() const
  {
    std::string extra_bytes;
    if (extra.save)
      {
        std::ostringstream out(std::ios::binary);
        extra.save(out);
        extra_bytes = out.str();
      }
    write_atomically(checkpoint.file, [&](const std::filesystem::path &tmp) {
      // Built in memory, written by the checked write (open, write and
      // close each checked, as every output file).
      std::ostringstream out(std::ios::binary);
      dem::binary::write_tag(out, checkpoint_tag);
      dem::binary::write(out, parameters.seed);
      dem::binary::write(out, parameters.inertial_number);
      dem::binary::write(out, parameters.adhesion_index);
      dem::binary::write(out, earlier_wall + session_wall_seconds());
      dem::binary::write(out, earlier_cpu + session_cpu_seconds());
      cell_.save_state(out);
      recorder.save(out);
      dem::binary::write(out, extra_bytes);
      write_file(tmp, out.str());
    });
  }


  bool
  ShearRunner::load_checkpoint()
  {
    if (!keeps_checkpoints() || !checkpoint.resume ||
        !std::filesystem::exists(checkpoint.file))
      return false;
    std::ifstream in(checkpoint.file, std::ios::binary);
    try
      {
        const std::size_t layout = dem::binary::expect_tag_among(
          in, {checkpoint_tag, legacy_shear_tag, legacy_campaign_tag});
        if (layout != legacy_shear_layout)
          {
            std::uint64_t seed            = 0;
            double        inertial_number = 0, adhesion_index = 0;
            dem::binary::read(in, seed);
            dem::binary::read(in, inertial_number);
            dem::binary::read(in, adhesion_index);
            if (seed != parameters.seed ||
                inertial_number != parameters.inertial_number ||
                adhesion_index != parameters.adhesion_index)
              throw std::runtime_error("written for another cell (seed, I "
                                       "or eta differ)");
            dem::binary::read(in, earlier_wall);
            dem::binary::read(in, earlier_cpu);
          }
        cell_.load_state(in);
        recorder.load(in);
        if (layout == current_layout)
          {
            std::string extra_bytes;
            dem::binary::read(in, extra_bytes);
            std::istringstream extra_in(extra_bytes, std::ios::binary);
            if (extra.load && !extra_bytes.empty())
              extra.load(extra_in);
          }
        else if (layout == legacy_shear_layout && extra.load)
          extra.load(in);
      }
    catch (const std::exception &e)
      {
        throw OutputError("cannot resume from '" + checkpoint.file.string() +
                          "': " + e.what());
      }
    return true;
  }
} // namespace cohflow::coupling
