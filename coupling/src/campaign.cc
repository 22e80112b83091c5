#include <coupling/campaign.h>
#include <coupling/output_directory.h>
#include <coupling/shear_recorder.h>
#include <dem/binary_io.h>

// The C API only (MPI::MPI_C): no C++ bindings.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

namespace cohflow::coupling
{
  namespace
  {
    using Clock = std::chrono::steady_clock;

    double
    seconds_since(Clock::time_point start)
    {
      return std::chrono::duration<double>(Clock::now() - start).count();
    }

    /// CPU time of the calling thread: a cell's cost on one core, whatever
    /// else the machine runs.
    double
    thread_cpu_seconds()
    {
      timespec t{};
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
      return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
    }

    /// Runs a cell; never throws. The campaign, not the runner, owns the
    /// key, targets and seed of the record; it adds this session's wall
    /// and CPU time to what the runner reports from earlier sessions.
    RunRecord
    run_safely(const CellRunner &runner, const CellTask &task)
    {
      const auto   start     = Clock::now();
      const double cpu_start = thread_cpu_seconds();
      RunRecord    record;
      try
        {
          record = runner(task);
        }
      catch (const std::exception &e)
        {
          record        = RunRecord();
          record.status = CellStatus::failed;
          record.reason = e.what();
        }
      catch (...)
        {
          record        = RunRecord();
          record.status = CellStatus::failed;
          record.reason = "unknown exception";
        }
      record.key                    = task.key;
      record.target_inertial_number = task.inertial_number;
      record.target_adhesion_index  = task.adhesion_index;
      record.seed                   = task.seed;
      record.wall_seconds += seconds_since(start);
      record.cpu_seconds += thread_cpu_seconds() - cpu_start;
      return record;
    }

    /// Hands out the pending cells, at most @p limit of them.
    class Dispenser
    {
    public:
      Dispenser(std::vector<CellTask> tasks, std::size_t limit)
        : tasks(std::move(tasks))
        , limit(limit == 0 ? this->tasks.size() :
                             std::min(limit, this->tasks.size()))
      {}

      std::optional<CellTask>
      take()
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (next >= limit)
          return std::nullopt;
        return tasks[next++];
      }

      std::size_t
      n_to_run() const
      {
        return limit;
      }

      /// Hands out nothing more.
      void
      stop()
      {
        std::lock_guard<std::mutex> lock(mutex);
        limit = next;
      }

    private:
      std::mutex            mutex;
      std::vector<CellTask> tasks;
      std::size_t           limit;
      std::size_t           next = 0;
    };

    /// Finished records of the local worker threads, for the main thread.
    class Mailbox
    {
    public:
      void
      post(RunRecord r)
      {
        {
          std::lock_guard<std::mutex> lock(mutex);
          records.push_back(std::move(r));
        }
        ready.notify_one();
      }

      void
      worker_done()
      {
        {
          std::lock_guard<std::mutex> lock(mutex);
          ++workers_done;
        }
        ready.notify_one();
      }

      /// Waits up to @p timeout for a record; all pending records.
      std::deque<RunRecord>
      collect(std::chrono::milliseconds timeout)
      {
        std::unique_lock<std::mutex> lock(mutex);
        ready.wait_for(lock, timeout, [&] {
          return !records.empty() || workers_done == n_workers;
        });
        return std::exchange(records, {});
      }

      bool
      all_workers_done()
      {
        std::lock_guard<std::mutex> lock(mutex);
        return workers_done == n_workers && records.empty();
      }

      unsigned int n_workers = 0;

    private:
      std::mutex              mutex;
      std::condition_variable ready;
      std::deque<RunRecord>   records;
      unsigned int            workers_done = 0;
    };

    // --- byte strings for MPI messages (same build on every rank)
    void
    write_task(std::ostream &out, const CellTask &t)
    {
      dem::binary::write(out, std::uint64_t(t.key.i_index));
      dem::binary::write(out, std::uint64_t(t.key.eta_index));
      dem::binary::write(out, std::uint64_t(t.key.replica));
      dem::binary::write(out, t.inertial_number);
      dem::binary::write(out, t.adhesion_index);
      dem::binary::write(out, t.seed);
    }

    CellTask
    read_task(std::istream &in)
    {
      CellTask      t;
      std::uint64_t i, j, r;
      dem::binary::read(in, i);
      dem::binary::read(in, j);
      dem::binary::read(in, r);
      t.key = {i, j, r};
      dem::binary::read(in, t.inertial_number);
      dem::binary::read(in, t.adhesion_index);
      dem::binary::read(in, t.seed);
      return t;
    }

    std::string
    encode(const CellTask &t)
    {
      std::ostringstream out(std::ios::binary);
      write_task(out, t);
      return out.str();
    }

    CellTask
    decode_task(const std::string &bytes)
    {
      std::istringstream in(bytes, std::ios::binary);
      return read_task(in);
    }

    std::string
    encode(const RunRecord &r)
    {
      std::ostringstream out(std::ios::binary);
      write_task(
        out,
        {r.key, r.target_inertial_number, r.target_adhesion_index, r.seed});
      dem::binary::write(out, int(r.status));
      dem::binary::write(out, r.reason);
      dem::binary::write(out, r.wall_seconds);
      dem::binary::write(out, r.cpu_seconds);
      dem::binary::write(out, std::uint64_t(r.steady_records));
      dem::binary::write(out, std::uint64_t(r.values.size()));
      for (const auto &[name, e] : r.values)
        {
          dem::binary::write(out, name);
          dem::binary::write(out, e.mean);
          dem::binary::write(out, e.std);
          dem::binary::write(out, e.standard_error);
        }
      return out.str();
    }

    RunRecord
    decode_record(const std::string &bytes)
    {
      std::istringstream in(bytes, std::ios::binary);
      RunRecord          r;
      const CellTask     t     = read_task(in);
      r.key                    = t.key;
      r.target_inertial_number = t.inertial_number;
      r.target_adhesion_index  = t.adhesion_index;
      r.seed                   = t.seed;
      int status               = 0;
      dem::binary::read(in, status);
      r.status = status_from_int(status);
      dem::binary::read(in, r.reason);
      dem::binary::read(in, r.wall_seconds);
      dem::binary::read(in, r.cpu_seconds);
      std::uint64_t n = 0;
      dem::binary::read(in, n);
      r.steady_records = n;
      dem::binary::read(in, n);
      for (std::uint64_t k = 0; k < n; ++k)
        {
          std::string name;
          Estimate    e;
          dem::binary::read(in, name);
          dem::binary::read(in, e.mean);
          dem::binary::read(in, e.std);
          dem::binary::read(in, e.standard_error);
          r.values[name] = e;
        }
      return r;
    }

    enum Tag : int
    {
      tag_result = 101, ///< worker -> root: a record, or empty (first ask)
      tag_task   = 102, ///< root -> worker: a task
      tag_stop   = 103  ///< root -> worker: no more tasks
    };

    void
    send(const std::string &bytes, int rank, int tag, MPI_Comm comm)
    {
      MPI_Send(bytes.data(), int(bytes.size()), MPI_CHAR, rank, tag, comm);
    }

    std::string
    receive(const MPI_Status &probed, MPI_Comm comm)
    {
      int n = 0;
      MPI_Get_count(&probed, MPI_CHAR, &n);
      std::string bytes(std::size_t(n), '\0');
      MPI_Recv(bytes.data(),
               n,
               MPI_CHAR,
               probed.MPI_SOURCE,
               probed.MPI_TAG,
               comm,
               MPI_STATUS_IGNORE);
      return bytes;
    }

    /// A non-root rank: ask, run, return the record, until told to stop.
    void
    serve(const CellRunner &runner, MPI_Comm comm)
    {
      std::string reply; // empty: the first request
      for (;;)
        {
          send(reply, 0, tag_result, comm);
          MPI_Status status;
          MPI_Probe(0, MPI_ANY_TAG, comm, &status);
          const std::string bytes = receive(status, comm);
          if (status.MPI_TAG == tag_stop)
            return;
          reply = encode(run_safely(runner, decode_task(bytes)));
        }
    }

    /// The gathering side: merges records, persists, reports.
    class Gatherer
    {
    public:
      Gatherer(RheologyTable         &table,
               const CampaignOptions &options,
               std::size_t            n_to_run)
        : table(table)
        , options(options)
        , n_to_run(n_to_run)
      {}

      void
      merge(const RunRecord &r)
      {
        table.add_run(r);
        ++report.ran;
        if (r.status == CellStatus::failed)
          ++report.failed;
        if (options.persist)
          options.persist(table);
        if (options.progress)
          {
            CampaignProgress p;
            p.done_total = table.runs().size();
            p.n_cells    = table.n_cells();
            p.done_now   = report.ran;
            p.elapsed    = seconds_since(start);
            p.eta  = p.elapsed / report.ran * double(n_to_run - report.ran);
            p.last = &table.runs().back();
            options.progress(p);
          }
      }

      CampaignReport          report;
      const Clock::time_point start = Clock::now();

    private:
      RheologyTable         &table;
      const CampaignOptions &options;
      std::size_t            n_to_run;
    };

    /// Root: local workers plus, with @p n_ranks > 1, the task farm.
    void
    gather(Gatherer         &gatherer,
           Dispenser        &dispenser,
           const CellRunner &runner,
           unsigned int      n_threads,
           MPI_Comm          comm,
           int               n_ranks)
    {
      // A merge that throws (the table cannot be written) stops the
      // handing out; running cells finish, remote ranks are released, and
      // the first error is rethrown at the end.
      std::exception_ptr error;
      const auto         merge = [&](const RunRecord &r) {
        try
          {
            gatherer.merge(r);
          }
        catch (...)
          {
            if (!error)
              error = std::current_exception();
            dispenser.stop();
          }
      };
      Mailbox mailbox;
      mailbox.n_workers = n_threads;
      std::vector<std::thread> workers;
      for (unsigned int k = 0; k < n_threads; ++k)
        workers.emplace_back([&] {
          while (const auto task = dispenser.take())
            mailbox.post(run_safely(runner, *task));
          mailbox.worker_done();
        });

      int remote_running = n_ranks - 1;
      while (remote_running > 0 || !mailbox.all_workers_done())
        {
          bool busy = false;
          if (remote_running > 0)
            {
              int        flag = 0;
              MPI_Status status;
              MPI_Iprobe(MPI_ANY_SOURCE, tag_result, comm, &flag, &status);
              if (flag)
                {
                  busy                    = true;
                  const std::string bytes = receive(status, comm);
                  if (!bytes.empty())
                    merge(decode_record(bytes));
                  if (const auto task = dispenser.take())
                    send(encode(*task), status.MPI_SOURCE, tag_task, comm);
                  else
                    {
                      send("", status.MPI_SOURCE, tag_stop, comm);
                      --remote_running;
                    }
                }
            }
          const auto wait = std::chrono::milliseconds(
            busy ? 0 : (remote_running > 0 ? 5 : 200));
          for (const auto &r : mailbox.collect(wait))
            merge(r);
        }
      for (auto &w : workers)
        w.join();
      for (const auto &r : mailbox.collect(std::chrono::milliseconds(0)))
        merge(r);
      if (error)
        std::rethrow_exception(error);
    }
  } // namespace

  std::uint64_t
  cell_seed(const RheologyTable &t, const CellKey &k)
  {
    const std::size_t nj = t.adhesion_indices().size();
    return t.provenance.base_seed +
           (k.i_index * nj + k.eta_index) * t.n_replicas() + k.replica;
  }

  std::vector<CellTask>
  pending_cells(const RheologyTable &t)
  {
    // From the largest I down, every adhesion index at each I (eta = 0
    // first): the sweeps per step, so the cost, grow as I falls and eta
    // rises, and a campaign stopped part-way holds complete high-I columns
    // over all eta, which the cohesion, collapse and nu_max fits need
    // (the quasi-static cohesive cells, the slowest and the most often
    // banded, come last).
    std::vector<CellTask> tasks;
    const std::size_t     n_i = t.inertial_numbers().size();
    for (std::size_t i = n_i; i-- > 0;)
      for (std::size_t j = 0; j < t.adhesion_indices().size(); ++j)
        for (std::size_t r = 0; r < t.n_replicas(); ++r)
          {
            const CellKey key{i, j, r};
            if (!t.has_run(key))
              tasks.push_back({key,
                               t.inertial_numbers()[i],
                               t.adhesion_indices()[j],
                               cell_seed(t, key)});
          }
    return tasks;
  }

  CampaignReport
  run_campaign(RheologyTable         &table,
               const CellRunner      &runner,
               const CampaignOptions &options)
  {
    int mpi_on = 0, rank = 0, n_ranks = 1;
    MPI_Initialized(&mpi_on);
    MPI_Comm comm = MPI_COMM_NULL;
    if (mpi_on)
      {
        MPI_Comm_dup(MPI_COMM_WORLD, &comm); // our own message space
        MPI_Comm_rank(comm, &rank);
        MPI_Comm_size(comm, &n_ranks);
      }
    CampaignReport report;
    if (rank != 0)
      serve(runner, comm);
    else
      {
        Dispenser dispenser(pending_cells(table), options.max_cells);
        Gatherer  gatherer(table, options, dispenser.n_to_run());
        gather(gatherer,
               dispenser,
               runner,
               std::max(1u, options.threads),
               comm,
               n_ranks);
        report         = gatherer.report;
        report.skipped = table.runs().size() - report.ran;
        report.pending = table.n_cells() - table.runs().size();
        report.seconds = seconds_since(gatherer.start);
      }
    if (mpi_on)
      MPI_Comm_free(&comm);
    return report;
  }

  // ------------------------------------------------------------ real DEM

  namespace
  {
    std::string
    join(const std::vector<std::string> &lines)
    {
      std::string out;
      for (const auto &l : lines)
        out += (out.empty() ? "" : "; ") + l;
      return out;
    }

    CellStatus
    status_of(const ShearSummary &s)
    {
      if (s.band.shear_band)
        return CellStatus::shear_band;
      if (!s.steady.reached || !s.errors_converged ||
          s.nlgs_steps_not_converged > 0)
        return CellStatus::not_converged;
      return CellStatus::ok;
    }
  } // namespace

  std::filesystem::path
  cell_checkpoint_file(const ShearCellSetup &setup, const CellKey &key)
  {
    if (setup.checkpoint_directory.empty() || !(setup.checkpoint_interval > 0))
      return {};
    return setup.checkpoint_directory / (cell_name(key) + ".checkpoint");
  }

  namespace
  {
    constexpr const char *cell_checkpoint_tag = "cohflow campaign cell v1";

    /// A cell part-way through its shear: the DEM state, the records so
    /// far and the time spent, on disk at record boundaries (where the
    /// recorder's accumulators are empty), so that a resumed cell takes
    /// the uninterrupted one's steps and records bit for bit.
    class CellProgress
    {
    public:
      CellProgress(const ShearCellSetup &setup, const CellTask &task)
        : file(cell_checkpoint_file(setup, task.key))
        , task(task)
        , interval(setup.checkpoint_interval)
        , session_start(Clock::now())
        , session_cpu_start(thread_cpu_seconds())
      {}

      /// Restores @p cell and @p recorder from the checkpoint if there is
      /// one; throws for one of another task or a corrupt file.
      bool
      restore(dem::ShearCell &cell, ShearRecorder &recorder)
      {
        if (file.empty() || !std::filesystem::exists(file))
          return false;
        std::ifstream in(file, std::ios::binary);
        try
          {
            dem::binary::expect_tag(in, cell_checkpoint_tag);
            std::uint64_t seed            = 0;
            double        inertial_number = 0, adhesion_index = 0;
            dem::binary::read(in, seed);
            dem::binary::read(in, inertial_number);
            dem::binary::read(in, adhesion_index);
            if (seed != task.seed || inertial_number != task.inertial_number ||
                adhesion_index != task.adhesion_index)
              throw std::runtime_error("written for another cell (seed, I "
                                       "or eta differ)");
            dem::binary::read(in, earlier_wall);
            dem::binary::read(in, earlier_cpu);
            cell.load_state(in);
            recorder.load(in);
          }
        catch (const std::exception &e)
          {
            throw std::runtime_error("cannot resume the cell from '" +
                                     file.string() + "': " + e.what());
          }
        next = (std::floor(cell.strain() / interval + 1e-9) + 1) * interval;
        return true;
      }

      void
      started_fresh()
      {
        next = interval;
      }

      /// Saves a checkpoint when @p cell has passed the next interval.
      void
      after_record(const dem::ShearCell &cell, const ShearRecorder &recorder)
      {
        if (file.empty() || cell.strain() < next)
          return;
        write_atomically(file, [&](const std::filesystem::path &tmp) {
          std::ofstream out(tmp, std::ios::binary);
          dem::binary::write_tag(out, cell_checkpoint_tag);
          dem::binary::write(out, task.seed);
          dem::binary::write(out, task.inertial_number);
          dem::binary::write(out, task.adhesion_index);
          dem::binary::write(out, wall_seconds());
          dem::binary::write(out, cpu_seconds());
          cell.save_state(out);
          recorder.save(out);
          out.flush();
          if (!out)
            throw OutputError("cannot write the checkpoint " + tmp.string());
        });
        next += interval;
      }

      /// The cell is done: its record is about to enter the table.
      void
      finished() const
      {
        if (!file.empty())
          std::filesystem::remove(file);
      }

      /// Spent in earlier sessions (up to their last checkpoint): the
      /// campaign adds this session's time.
      double
      earlier_wall_seconds() const
      {
        return earlier_wall;
      }

      double
      earlier_cpu_seconds() const
      {
        return earlier_cpu;
      }

    private:
      std::filesystem::path file;
      CellTask              task;
      double                interval;
      double                next         = 0;
      double                earlier_wall = 0;
      double                earlier_cpu  = 0;
      Clock::time_point     session_start;
      double                session_cpu_start;

      double
      wall_seconds() const
      {
        return earlier_wall + seconds_since(session_start);
      }

      double
      cpu_seconds() const
      {
        return earlier_cpu + thread_cpu_seconds() - session_cpu_start;
      }
    };
  } // namespace

  RunRecord
  run_shear_cell(const ShearCellSetup &setup, const CellTask &task)
  {
    dem::ShearCellParameters p = setup.cell;
    p.inertial_number          = task.inertial_number;
    p.adhesion_index           = task.adhesion_index;
    p.seed                     = task.seed;
    dem::ShearCell cell(p);

    // The recorder of `cohflow shear`: a campaign cell measures exactly as
    // a single run does.
    const std::size_t bins =
      setup.profile_bins > 0 ?
        setup.profile_bins :
        std::max<std::size_t>(4, std::lround(setup.estimated_height));
    const dem::MeasurementSettings settings =
      ShearRecorder::settings_for(cell, setup.settings, bins);
    ShearRecorder recorder(settings, p.record_interval);
    CellProgress  progress(setup, task);
    if (!progress.restore(cell, recorder))
      {
        cell.prepare();
        progress.started_fresh();
      }
    recorder.start(cell);
    while (cell.strain() < p.shear_strain)
      {
        cell.advance();
        if (recorder.after_step(cell, cell.snapshot()))
          {
            progress.after_record(cell, recorder);
            if (setup.on_record)
              setup.on_record(task, cell.strain());
          }
      }
    const ShearTimeSeries &series  = recorder.series();
    const ShearSummary     summary = summarize(series, setup.rules);

    RunRecord record;
    record.wall_seconds   = progress.earlier_wall_seconds();
    record.cpu_seconds    = progress.earlier_cpu_seconds();
    record.status         = status_of(summary);
    record.reason         = join(summary.warnings());
    record.steady_records = summary.steady.n;
    for (const auto &name : measured_quantities())
      {
        const auto &s       = summary[name];
        record.values[name] = {s.mean, s.std, s.standard_error};
      }
    // The measured eta as fc/(<p> d), with the time-averaged p, as q/p is a
    // ratio of time averages: the mean of the per-record eta = fc/(p_t d)
    // is biased high by the record-to-record swings of p (Jensen; +100% in
    // an 80-disk cell). Errors by the delta method.
    const auto  &pressure = record.values.at("p");
    const double eta =
      p.adhesion_index * settings.normal_stress / pressure.mean;
    record.values["adhesion_index"] = {eta,
                                       eta * pressure.std / pressure.mean,
                                       eta * pressure.standard_error /
                                         pressure.mean};
    progress.finished();
    return record;
  }
} // namespace cohflow::coupling
