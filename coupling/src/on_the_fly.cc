#include <coupling/on_the_fly.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace cohflow::coupling
{
  namespace
  {
    /// The node indices around @p x on @p axis: two bracketing nodes, one
    /// where x sits on a node (when @p single_on_node), the edge interval
    /// outside; t is x's position between the two (in ln x if @p log).
    struct Bracket
    {
      std::vector<std::size_t> nodes;
      double                   t       = 0;
      bool                     outside = false;
    };

    Bracket
    bracket(const std::vector<double> &axis,
            double                     x,
            bool                       log,
            bool                       single_on_node)
    {
      Bracket    b;
      const auto n        = axis.size();
      const auto position = [&](double v) { return log ? std::log(v) : v; };
      if (single_on_node || n == 1)
        for (std::size_t k = 0; k < n; ++k)
          if (axis[k] == x)
            {
              b.nodes = {k};
              return b;
            }
      if (n == 1)
        {
          b.nodes   = {0};
          b.outside = true;
          return b;
        }
      std::size_t k = 0;
      if (x <= axis.front())
        {
          b.outside = x < axis.front();
          k         = 0;
        }
      else if (x >= axis.back())
        {
          b.outside = x > axis.back();
          k         = n - 2;
        }
      else
        k = std::size_t(std::upper_bound(axis.begin(), axis.end(), x) -
                        axis.begin()) -
            1;
      const double x0 = position(axis[k]), x1 = position(axis[k + 1]);
      b.t     = std::clamp((position(x) - x0) / (x1 - x0), 0.0, 1.0);
      b.nodes = {k, k + 1};
      return b;
    }
  } // namespace

  void
  OracleCounts::merge(const OracleCounts &o)
  {
    queries += o.queries;
    from_table += o.from_table;
    missing += o.missing;
    replicas_requested += o.replicas_requested;
    noisy += o.noisy;
    unresolved += o.unresolved;
    outside_grid += o.outside_grid;
    largest_error_answered =
      std::max(largest_error_answered, o.largest_error_answered);
  }

  OnTheFlyRheology::OnTheFlyRheology(const GrainProperties          &grains,
                                     const RheologyTable            &table,
                                     std::shared_ptr<const Rheology> prior,
                                     double                          tolerance,
                                     const std::string              &source)
    : Rheology(grains)
    , table(table)
    , prior(std::move(prior))
    , tolerance(tolerance)
  {
    for (const auto &run : table.runs())
      {
        const auto node = std::make_pair(run.key.i_index, run.key.eta_index);
        ++replicas_run[node];
        if (run.status != CellStatus::ok && !not_ok.count(node))
          not_ok[node] = to_string(run.status) +
                         (run.reason.empty() ? "" : ": " + run.reason);
      }
    // The nodes without a cell hold the prior's value (unflagged: the
    // stencil check, not the table, knows they are virtual), so that one
    // continuous interpolation answers every query: a patchwork of prior
    // and table would jump at the edge of the covered region, and a jump
    // in tau(I) is a non-monotone flow curve the solver cannot converge on.
    RheologyTable completed = table;
    for (std::size_t i = 0; i < table.inertial_numbers().size(); ++i)
      for (std::size_t j = 0; j < table.adhesion_indices().size(); ++j)
        if (!replicas_run.count({i, j}))
          {
            CellTask node;
            node.key             = {i, j, 0};
            node.inertial_number = table.inertial_numbers()[i];
            node.adhesion_index  = table.adhesion_indices()[j];
            if (node.adhesion_index > 0 && !(grains.adhesion_force > 0))
              continue; // never asked for without adhesion
            completed.add_run(closed_form_cell(*this->prior, node, 0));
          }
    try
      {
        tabulated = std::make_unique<TabulatedRheology>(grains,
                                                        completed,
                                                        OutOfRangePolicy::clamp,
                                                        source);
      }
    catch (const TableError &)
      {
        // No row with two usable points (a grid of one I): the prior
        // answers everything.
      }
  }

  OnTheFlyRheology::Stencil
  OnTheFlyRheology::stencil(double I, double eta) const
  {
    const Bracket bi = bracket(table.inertial_numbers(), I, true, false);
    const Bracket be = bracket(table.adhesion_indices(), eta, false, true);
    Stencil s{bi.nodes, be.nodes, bi.nodes, bi.t, bi.outside || be.outside};
    const std::size_t n = table.inertial_numbers().size();
    if (s.i.front() > 0)
      s.i_support.insert(s.i_support.begin(), s.i.front() - 1);
    if (s.i.back() + 1 < n)
      s.i_support.push_back(s.i.back() + 1);
    return s;
  }

  double
  OnTheFlyRheology::error_estimate(const Stencil &s, double I, double eta) const
  {
    const TableSample here = tabulated->sample(I, eta);
    if (!(here.q_over_p > 0))
      return std::numeric_limits<double>::infinity();
    double noise = here.standard_error / here.q_over_p;
    if (!std::isfinite(noise))
      noise = std::numeric_limits<double>::infinity();
    // Interpolation in ln I: the cubic against the linear interpolant
    // between the bracketing nodes. A clamped query (outside the grid) has
    // no estimate: it is counted as outside instead.
    double interpolation = 0;
    if (s.i.size() == 2 && !s.outside)
      {
        const auto  &axis   = table.inertial_numbers();
        const double a      = tabulated->sample(axis[s.i[0]], eta).q_over_p;
        const double b      = tabulated->sample(axis[s.i[1]], eta).q_over_p;
        const double linear = (1 - s.t) * a + s.t * b;
        interpolation += std::abs(here.q_over_p - linear) / here.q_over_p;
      }
    // Interpolation in eta is linear between two rows: the quadratic
    // through them and the next row against it.
    const auto &rows = table.adhesion_indices();
    if (s.eta.size() == 2 && rows.size() >= 3 && !s.outside)
      {
        const std::size_t j0        = s.eta[0] > 0 ? s.eta[0] - 1 : s.eta[0];
        const double      e[3]      = {rows[j0], rows[j0 + 1], rows[j0 + 2]};
        double            quadratic = 0, linear = 0;
        for (int k = 0; k < 3; ++k)
          {
            const double v = tabulated->sample(I, e[k]).q_over_p;
            double       w = 1;
            for (int m = 0; m < 3; ++m)
              if (m != k)
                w *= (eta - e[m]) / (e[k] - e[m]);
            quadratic += w * v;
          }
        const double lo = rows[s.eta[0]], hi = rows[s.eta[1]];
        const double t = (eta - lo) / (hi - lo);
        linear         = (1 - t) * tabulated->sample(I, lo).q_over_p +
                 t * tabulated->sample(I, hi).q_over_p;
        interpolation += std::abs(quadratic - linear) / here.q_over_p;
      }
    return noise + interpolation;
  }

  bool
  OnTheFlyRheology::request_replicas(const Stencil     &s,
                                     std::set<CellKey> &asked) const
  {
    bool requested = false;
    for (const auto i : s.i_support)
      for (const auto j : s.eta)
        {
          const auto        it = replicas_run.find({i, j});
          const std::size_t r  = it == replicas_run.end() ? 0 : it->second;
          if (r < table.n_replicas())
            {
              asked.insert({i, j, r});
              requested = true;
            }
        }
    return requested;
  }

  StressState
  OnTheFlyRheology::at_inertial_number(double I, double p) const
  {
    const double  eta = grain.adhesion_force > 0 ?
                          grain.adhesion_force / (p * grain.diameter) :
                          0.0;
    const Stencil s   = stencil(I, eta);

    std::lock_guard<std::mutex> lock(mutex);
    // Not recording: answered as it would be, nothing asked for or counted.
    std::set<CellKey> ignored;
    auto             &asked = recording ? wanted : ignored;
    OracleCounts      scratch;
    auto             &tally = recording ? this->tally : scratch;
    ++tally.queries;
    tally.outside_grid += s.outside ? 1 : 0;
    bool missing = false, unusable = false;
    for (const auto i : s.i_support)
      for (const auto j : s.eta)
        if (!replicas_run.count({i, j}))
          {
            asked.insert({i, j, 0});
            missing = true;
          }
        else if (const auto bad = not_ok.find({i, j}); bad != not_ok.end())
          {
            if (recording)
              unusable_nodes[{i, j, 0}] = bad->second;
            unusable = true;
          }
    if (!tabulated)
      {
        ++tally.missing;
        return prior->at_inertial_number(I, p);
      }
    if (missing)
      {
        ++tally.missing;
        return tabulated->at_inertial_number(I, p);
      }
    if (unusable)
      {
        ++tally.unresolved;
        return tabulated->at_inertial_number(I, p);
      }
    const double error = error_estimate(s, I, eta);
    if (error > tolerance)
      {
        if (request_replicas(s, asked))
          {
            ++tally.replicas_requested;
            return tabulated->at_inertial_number(I, p);
          }
        ++tally.noisy;
        return tabulated->at_inertial_number(I, p);
      }
    ++tally.from_table;
    tally.largest_error_answered =
      std::max(tally.largest_error_answered, error);
    return tabulated->at_inertial_number(I, p);
  }

  void
  OnTheFlyRheology::record_requests(bool on) const
  {
    std::lock_guard<std::mutex> lock(mutex);
    recording = on;
  }

  std::vector<CellKey>
  OnTheFlyRheology::pending() const
  {
    std::lock_guard<std::mutex> lock(mutex);
    return {wanted.begin(), wanted.end()};
  }

  std::map<CellKey, std::string>
  OnTheFlyRheology::unusable() const
  {
    std::lock_guard<std::mutex> lock(mutex);
    return unusable_nodes;
  }

  OracleCounts
  OnTheFlyRheology::counts() const
  {
    std::lock_guard<std::mutex> lock(mutex);
    return tally;
  }

  RunRecord
  closed_form_cell(const Rheology &law,
                   const CellTask &task,
                   double          relative_error)
  {
    const auto  &g   = law.grains();
    const double eta = task.adhesion_index;
    if (eta > 0 && !(g.adhesion_force > 0))
      throw std::invalid_argument(
        "closed-form cell at eta > 0 with no adhesion force");
    const double p = eta > 0 ? g.adhesion_force / (eta * g.diameter) : 1.0;
    const double q_over_p =
      law.at_inertial_number(task.inertial_number, p).shear_stress / p;
    RunRecord r;
    r.key                       = task.key;
    r.target_inertial_number    = task.inertial_number;
    r.target_adhesion_index     = eta;
    r.seed                      = task.seed;
    r.status                    = CellStatus::ok;
    r.steady_records            = 100;
    const auto exact            = [](double v) { return Estimate{v, 0, 0}; };
    r.values["q_over_p"]        = {q_over_p,
                                   relative_error * q_over_p * 10,
                                   relative_error * q_over_p};
    r.values["inertial_number"] = exact(task.inertial_number);
    r.values["adhesion_index"]  = exact(eta);
    return r;
  }
} // namespace cohflow::coupling
