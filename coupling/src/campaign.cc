#include <coupling/campaign.h>
#include <coupling/output_directory.h>
#include <coupling/timing.h>
#include <dem/binary_io.h>

// The C API only (MPI::MPI_C): no C++ bindings.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>
#include <tuple>
#include <utility>

namespace cohflow::coupling
{
  namespace
  {
    /// Runs a cell; never throws. The campaign, not the runner, owns the
    /// key, targets and seed of the record; it adds this session's wall
    /// and CPU time to what the runner reports from earlier sessions.
    /// Empty when the cell was interrupted (CellInterrupted) or could not
    /// be run for the environment's sake (WriteError: its message in
    /// @p environment_failure): no record, the cell stays pending.
    std::optional<RunRecord>
    run_safely(const CellRunner &runner,
               const CellTask   &task,
               std::string      &environment_failure)
    {
      const auto   start     = Clock::now();
      const double cpu_start = thread_cpu_seconds();
      RunRecord    record;
      try
        {
          record = runner(task);
        }
      catch (const CellInterrupted &)
        {
          return std::nullopt;
        }
      catch (const WriteError &e)
        {
          environment_failure = e.what();
          return std::nullopt;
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
      Dispenser(std::vector<CellTask>        tasks,
                std::size_t                  limit,
                const std::function<bool()> &stop_requested)
        : tasks(std::move(tasks))
        , limit(limit == 0 ? this->tasks.size() :
                             std::min(limit, this->tasks.size()))
        , stop_requested(stop_requested)
      {}

      std::optional<CellTask>
      take()
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (stop_requested && stop_requested())
          limit = next;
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
      std::mutex                   mutex;
      std::vector<CellTask>        tasks;
      std::size_t                  limit;
      std::size_t                  next = 0;
      const std::function<bool()> &stop_requested;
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

      /// A cell stopped early: nothing to merge.
      void
      post_interrupted()
      {
        std::lock_guard<std::mutex> lock(mutex);
        ++n_interrupted;
      }

      /// A cell not run for the environment's sake: nothing to merge.
      void
      post_environment_failure(const std::string &reason)
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (n_environment++ == 0)
          environment_reason = reason;
      }

      std::pair<std::size_t, std::string>
      environment_failures()
      {
        std::lock_guard<std::mutex> lock(mutex);
        return {n_environment, environment_reason};
      }

      std::size_t
      interrupted()
      {
        std::lock_guard<std::mutex> lock(mutex);
        return n_interrupted;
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
      unsigned int            workers_done  = 0;
      std::size_t             n_interrupted = 0;
      std::size_t             n_environment = 0;
      std::string             environment_reason;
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
      tag_result      = 101, ///< worker -> root: a record, or empty (first ask)
      tag_task        = 102, ///< root -> worker: a task
      tag_stop        = 103, ///< root -> worker: no more tasks
      tag_interrupted = 104, ///< worker -> root: its cell stopped early
      tag_environment = 105  ///< worker -> root: a WriteError's message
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
          std::string environment_failure;
          const auto  record =
            run_safely(runner, decode_task(bytes), environment_failure);
          if (!record)
            {
              // Asks no more: the root answers with tag_stop.
              if (environment_failure.empty())
                send("", 0, tag_interrupted, comm);
              else
                send(environment_failure, 0, tag_environment, comm);
              MPI_Probe(0, tag_stop, comm, &status);
              receive(status, comm);
              return;
            }
          reply = encode(*record);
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
            {
              std::string environment_failure;
              if (auto record = run_safely(runner, *task, environment_failure))
                mailbox.post(std::move(*record));
              else
                {
                  if (environment_failure.empty())
                    mailbox.post_interrupted();
                  else
                    mailbox.post_environment_failure(environment_failure);
                  dispenser.stop();
                }
            }
          mailbox.worker_done();
        });

      int         remote_running     = n_ranks - 1;
      std::size_t remote_interrupted = 0;
      while (remote_running > 0 || !mailbox.all_workers_done())
        {
          bool busy = false;
          if (remote_running > 0)
            {
              int        flag = 0;
              MPI_Status status;
              // Only workers send to the root on this communicator.
              MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, comm, &flag, &status);
              if (flag)
                {
                  busy                    = true;
                  const std::string bytes = receive(status, comm);
                  if (status.MPI_TAG == tag_interrupted)
                    {
                      ++remote_interrupted;
                      dispenser.stop();
                    }
                  else if (status.MPI_TAG == tag_environment)
                    {
                      mailbox.post_environment_failure(bytes);
                      dispenser.stop();
                    }
                  else if (!bytes.empty())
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
      gatherer.report.interrupted = mailbox.interrupted() + remote_interrupted;
      std::tie(gatherer.report.environment_failures,
               gatherer.report.environment_reason) =
        mailbox.environment_failures();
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
    const auto wanted_cells = [](const RheologyTable   &t,
                                 const CampaignOptions &o) {
      auto cells = pending_cells(t);
      if (o.wanted)
        cells.erase(std::remove_if(cells.begin(),
                                   cells.end(),
                                   [&](const CellTask &c) {
                                     return !o.wanted(c.key);
                                   }),
                    cells.end());
      return cells;
    };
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
        Dispenser dispenser(wanted_cells(table, options),
                            options.max_cells,
                            options.stop_requested);
        Gatherer  gatherer(table, options, dispenser.n_to_run());
        gather(gatherer,
               dispenser,
               runner,
               std::max(1u, options.threads),
               comm,
               n_ranks);
        report         = gatherer.report;
        report.skipped = table.runs().size() - report.ran;
        report.pending = wanted_cells(table, options).size();
        report.seconds = seconds_since(gatherer.start);
      }
    if (mpi_on)
      MPI_Comm_free(&comm);
    return report;
  }
} // namespace cohflow::coupling
