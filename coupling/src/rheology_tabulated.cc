#include <coupling/fits.h>
#include <coupling/rheology_tabulated.h>
#include <coupling/version.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace cohflow::coupling
{
  // --- Steffen's monotone cubic

  MonotoneCubic::MonotoneCubic(std::vector<double> x, std::vector<double> y)
    : xs(std::move(x))
    , ys(std::move(y))
  {
    const std::size_t n = xs.size();
    if (n < 2 || ys.size() != n)
      throw std::invalid_argument(
        "monotone cubic: needs two or more nodes with one value each");
    for (std::size_t k = 0; k + 1 < n; ++k)
      if (!(xs[k + 1] > xs[k]))
        throw std::invalid_argument("monotone cubic: x must increase");
    std::vector<double> h(n - 1), s(n - 1);
    for (std::size_t k = 0; k + 1 < n; ++k)
      h[k] = xs[k + 1] - xs[k], s[k] = (ys[k + 1] - ys[k]) / h[k];
    ms.assign(n, s[0]); // two nodes: the straight line
    if (n == 2)
      return;
    // Interior: slope of the parabola through three nodes, limited so that
    // the cubic stays monotone on both sides (Steffen eq. 11).
    for (std::size_t i = 1; i + 1 < n; ++i)
      {
        const double p =
          (s[i - 1] * h[i] + s[i] * h[i - 1]) / (h[i - 1] + h[i]);
        ms[i] =
          (std::copysign(1.0, s[i - 1]) + std::copysign(1.0, s[i])) *
          std::min({std::abs(s[i - 1]), std::abs(s[i]), 0.5 * std::abs(p)});
      }
    // Ends: the one-sided parabola, limited the same way (Steffen eq. 26).
    auto end_slope = [](double s0, double s1, double h0, double h1) {
      const double p = s0 * (1 + h0 / (h0 + h1)) - s1 * h0 / (h0 + h1);
      if (p * s0 <= 0)
        return 0.0;
      return std::abs(p) > 2 * std::abs(s0) ? 2 * s0 : p;
    };
    ms[0]     = end_slope(s[0], s[1], h[0], h[1]);
    ms[n - 1] = end_slope(s[n - 2], s[n - 3], h[n - 2], h[n - 3]);
  }

  std::pair<std::size_t, double>
  MonotoneCubic::locate(double x) const
  {
    x = std::clamp(x, xs.front(), xs.back());
    const std::size_t k =
      std::min<std::size_t>(std::upper_bound(xs.begin(), xs.end(), x) -
                              xs.begin() - 1,
                            xs.size() - 2);
    return {k, (x - xs[k]) / (xs[k + 1] - xs[k])};
  }

  std::pair<double, double>
  MonotoneCubic::value_and_derivative(double x) const
  {
    const auto [k, t] = locate(x);
    const double h    = xs[k + 1] - xs[k];
    const double t2 = t * t, t3 = t2 * t;
    // Cubic Hermite basis on [x_k, x_k+1].
    const double value =
      (2 * t3 - 3 * t2 + 1) * ys[k] + (t3 - 2 * t2 + t) * h * ms[k] +
      (3 * t2 - 2 * t3) * ys[k + 1] + (t3 - t2) * h * ms[k + 1];
    const double slope = (6 * t2 - 6 * t) * (ys[k] - ys[k + 1]) / h +
                         (3 * t2 - 4 * t + 1) * ms[k] +
                         (3 * t2 - 2 * t) * ms[k + 1];
    return {value, slope};
  }

  // --- the law

  namespace
  {
    bool
    usable(CellStatus s)
    {
      return s == CellStatus::ok || s == CellStatus::not_converged ||
             s == CellStatus::shear_band;
    }

    std::string
    list(const std::vector<double> &values)
    {
      std::ostringstream out;
      for (std::size_t k = 0; k < values.size(); ++k)
        out << (k ? ", " : "") << values[k];
      return out.str();
    }
  } // namespace

  TabulatedRheology::TabulatedRheology(const GrainProperties      &grains,
                                       const RheologyTable        &table,
                                       OutOfRangePolicy            policy,
                                       const std::string          &source,
                                       const RheologyCoefficients &fallback)
    : Rheology(grains)
    , policy(policy)
    , source("rheology table '" + source + "'")
    , coeff(fallback)
    , table_material(table.provenance.material)
  {
    const auto         &I_axis   = table.inertial_numbers();
    const auto         &eta_axis = table.adhesion_indices();
    std::vector<double> dropped;
    double              offset_I = 0, offset_eta = 0;
    for (std::size_t j = 0; j < eta_axis.size(); ++j)
      {
        std::vector<double> x, y;
        Row                 row;
        row.eta = eta_axis[j];
        for (std::size_t i = 0; i < I_axis.size(); ++i)
          {
            const PointValues point = table.point(i, j);
            const auto        q     = point.fields.find("q_over_p");
            if (!usable(point.status) || q == point.fields.end() ||
                !std::isfinite(q->second.mean))
              continue;
            x.push_back(std::log(I_axis[i]));
            y.push_back(q->second.mean);
            row.standard_error.push_back(q->second.standard_error);
            row.flagged.push_back(point.status != CellStatus::ok);
            // The grid's targets are the nodes: say how far the cells'
            // measured I and eta are from them.
            if (const auto m = point.fields.find("inertial_number");
                m != point.fields.end() && std::isfinite(m->second.mean))
              offset_I =
                std::max(offset_I, std::abs(m->second.mean / I_axis[i] - 1));
            if (const auto m = point.fields.find("adhesion_index");
                m != point.fields.end() && std::isfinite(m->second.mean))
              offset_eta = std::max(offset_eta,
                                    std::abs(m->second.mean - eta_axis[j]) /
                                      std::max(eta_axis[j], 1.0));
          }
        if (x.size() < 2)
          {
            dropped.push_back(eta_axis[j]);
            continue;
          }
        // The data's own monotonicity (Steffen keeps it: the interpolant
        // decreases exactly where the data do).
        TableRowCheck c;
        c.adhesion_index = row.eta;
        bool first       = true;
        for (std::size_t k = 0; k + 1 < x.size(); ++k)
          {
            const double I0 = std::exp(x[k]), I1 = std::exp(x[k + 1]);
            const double slope = (y[k + 1] - y[k]) / (I1 - I0);
            c.check.min_slope =
              k == 0 ? slope : std::min(c.check.min_slope, slope);
            if (slope >= 0)
              continue;
            c.check.monotone = false;
            if (first)
              c.check.first_decreasing_I = I0;
            first                     = false;
            c.check.last_decreasing_I = I1;
            const double se =
              std::hypot(row.standard_error[k], row.standard_error[k + 1]);
            c.largest_drop_in_errors =
              std::max(c.largest_drop_in_errors,
                       se > 0 ? (y[k] - y[k + 1]) / se :
                                std::numeric_limits<double>::infinity());
          }
        if (!c.check.monotone)
          decreasing_rows.push_back(c);
        row.curve = MonotoneCubic(std::move(x), std::move(y));
        rows.push_back(std::move(row));
      }
    if (rows.empty())
      throw TableError(this->source +
                       ": no eta row has two usable (ok, not converged or "
                       "shear band) points with a q/p");

    std::ostringstream n;
    if (!dropped.empty())
      n << this->source << ": " << dropped.size()
        << " eta row(s) with fewer than two usable points are not used (eta = "
        << list(dropped) << "). ";
    if (!decreasing_rows.empty())
      {
        const auto         &r     = decreasing_rows.front();
        double              worst = 0;
        std::vector<double> etas;
        for (const auto &d : decreasing_rows)
          {
            etas.push_back(d.adhesion_index);
            worst = std::max(worst, d.largest_drop_in_errors);
          }
        n << this->source << ": q/p decreases with I at fixed eta in "
          << decreasing_rows.size() << " of " << rows.size()
          << " rows (eta = " << list(etas) << "; at eta = " << r.adhesion_index
          << " for I in [" << r.check.first_decreasing_I << ", "
          << r.check.last_decreasing_I << "]; largest drop " << worst
          << " standard errors): the tabulated flow curve is non-monotone "
             "there (steady solutions are not unique; shear banding). ";
      }
    if (offset_I > 0.05 || offset_eta > 0.05)
      n << this->source
        << ": the cells' measured I and eta depart from the grid targets by "
           "up to "
        << 100 * offset_I << " % and " << 100 * offset_eta
        << " % (interpolated on the targets). ";
    note = n.str();

    if (const auto f = table.fit("mu_of_I"); f && f->ok)
      try
        {
          coeff  = fitted_coefficients(table);
          fitted = true;
        }
      catch (const TableError &)
        {
          coeff = fallback; // no cohesion fit: keep the given coefficients
        }
    if (policy == OutOfRangePolicy::closed_form)
      try
        {
          RheologyParameters fitted{grains, fitted_coefficients(table), {}};
          closed_form = create_rheology("cohesive mu(I)", fitted);
        }
      catch (const std::exception &e)
        {
          throw TableError(this->source +
                           ": 'Out of range = closed form' needs the "
                           "table's fitted law: " +
                           e.what());
        }
  }

  std::pair<double, double>
  TabulatedRheology::adhesion_index_range() const
  {
    return {rows.front().eta, rows.back().eta};
  }

  std::pair<double, double>
  TabulatedRheology::inertial_number_range() const
  {
    double lo = rows.front().curve.front(), hi = rows.front().curve.back();
    for (const auto &r : rows)
      lo = std::min(lo, r.curve.front()), hi = std::max(hi, r.curve.back());
    return {std::exp(lo), std::exp(hi)};
  }

  TableSample
  TabulatedRheology::sample(double I, double eta) const
  {
    TableSample s;
    double      e = eta;
    s.below_eta   = e < rows.front().eta;
    s.above_eta   = e > rows.back().eta;
    e             = std::clamp(e, rows.front().eta, rows.back().eta);
    std::size_t j = 0;
    double      w = 0; // weight of row j + 1
    if (rows.size() > 1)
      {
        const auto it =
          std::upper_bound(rows.begin(),
                           rows.end(),
                           e,
                           [](double v, const Row &r) { return v < r.eta; });
        j = std::min<std::size_t>(
          std::max<std::ptrdiff_t>(it - rows.begin() - 1, 0), rows.size() - 2);
        w = (e - rows[j].eta) / (rows[j + 1].eta - rows[j].eta);
      }
    const std::pair<const Row *, double> stencil[2] = {
      {&rows[j], 1 - w}, {&rows[std::min(j + 1, rows.size() - 1)], w}};
    // Covered in I at this eta: the rows that carry weight.
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
    for (const auto &[row, weight] : stencil)
      if (weight > 0)
        lo = std::max(lo, row->curve.front()),
        hi = std::min(hi, row->curve.back());
    double x  = I > 0 ? std::log(I) : -std::numeric_limits<double>::infinity();
    s.below_I = x < lo;
    s.above_I = x > hi;
    x         = s.below_I ? lo : (s.above_I ? hi : x);

    double dq_dx = 0, variance = 0;
    for (const auto &[row, weight] : stencil)
      if (weight > 0)
        {
          const auto [y, dy] = row->curve.value_and_derivative(x);
          s.q_over_p += weight * y;
          dq_dx += weight * dy;
          // Linear weights of the stencil's two nodes in ln I.
          const auto [k, t] = row->curve.locate(x);
          const double a = weight * (1 - t), b = weight * t;
          variance +=
            a * a * row->standard_error[k] * row->standard_error[k] +
            b * b * row->standard_error[k + 1] * row->standard_error[k + 1];
          s.flagged = s.flagged || (a > 0 && row->flagged[k]) ||
                      (b > 0 && row->flagged[k + 1]);
        }
    s.dq_dI          = (s.below_I || s.above_I) ? 0.0 : dq_dx / I;
    s.standard_error = std::sqrt(variance);
    return s;
  }

  StressState
  TabulatedRheology::at_inertial_number(double I, double p) const
  {
    if (!(p > 0) || !std::isfinite(p))
      throw std::domain_error(source + " queried at pressure p = " +
                              std::to_string(p) + " (must be > 0)");
    const double      eta = grain.adhesion_force / (p * grain.diameter);
    const TableSample t   = sample(I, eta);
    if (std::lock_guard<std::mutex> lock(mutex); paused == 0)
      {
        ++counts.n_queries;
        counts.n_inside += t.inside();
        counts.n_below_I += t.below_I;
        counts.n_above_I += t.above_I;
        counts.n_below_eta += t.below_eta;
        counts.n_above_eta += t.above_eta;
        counts.min_I   = std::min(counts.min_I, I);
        counts.max_I   = std::max(counts.max_I, I);
        counts.min_eta = std::min(counts.min_eta, eta);
        counts.max_eta = std::max(counts.max_eta, eta);
        if (t.inside())
          {
            counts.n_flagged += t.flagged;
            const double r = t.standard_error / std::abs(t.q_over_p);
            if (std::isfinite(r))
              {
                ++counts.n_with_error;
                counts.sum_relative_error += r;
                counts.max_relative_error =
                  std::max(counts.max_relative_error, r);
              }
          }
      }
    if (!t.inside())
      {
        if (policy == OutOfRangePolicy::error)
          {
            const auto         Ir = inertial_number_range();
            const auto         er = adhesion_index_range();
            std::ostringstream out;
            out << source << ": query outside the table at I = " << I
                << ", eta = " << eta << " (p = " << p << " Pa; covered I in ["
                << Ir.first << ", " << Ir.second << "], eta in [" << er.first
                << ", " << er.second
                << "]); 'Out of range = clamp' or 'closed form' answer it";
            throw TableRangeError(out.str());
          }
        if (policy == OutOfRangePolicy::closed_form)
          return closed_form->at_inertial_number(I, p);
      }
    StressState s;
    s.inertial_number = I;
    s.adhesion_index  = eta;
    s.friction        = t.q_over_p; // the total q/p (no sin phi' / c split)
    s.shear_stress    = p * t.q_over_p;
    s.dtau_dI         = p * t.dq_dI;
    return s;
  }

  QueryCoverage
  TabulatedRheology::coverage() const
  {
    std::lock_guard<std::mutex> lock(mutex);
    QueryCoverage               c = counts;
    c.tracked                     = true;
    c.source                      = source;
    c.policy                      = to_string(policy);
    c.note                        = note;
    return c;
  }

  void
  TabulatedRheology::reset_coverage() const
  {
    std::lock_guard<std::mutex> lock(mutex);
    counts = QueryCoverage();
  }

  void
  TabulatedRheology::pause_counting() const
  {
    std::lock_guard<std::mutex> lock(mutex);
    ++paused;
  }

  void
  TabulatedRheology::resume_counting() const
  {
    std::lock_guard<std::mutex> lock(mutex);
    --paused;
  }

  const std::filesystem::path &
  required_table_file(const RheologyParameters &parameters,
                      const std::string        &law)
  {
    if (parameters.table.file.empty())
      throw TableError("the '" + law +
                       "' law needs a table file (subsection Rheology, "
                       "'Table file')");
    return parameters.table.file;
  }

  std::unique_ptr<Rheology>
  make_tabulated_rheology(const RheologyParameters &parameters)
  {
    const auto   &file        = required_table_file(parameters, "DEM table");
    RheologyTable table       = read_table(file);
    table.provenance.material = material_of(table, parameters.table);
    return std::make_unique<TabulatedRheology>(parameters.grains,
                                               table,
                                               parameters.table.out_of_range,
                                               file.string(),
                                               parameters.coefficients);
  }

  std::vector<double>
  spaced(double a, double b, std::size_t n, bool logarithmic)
  {
    std::vector<double> v(n, a);
    for (std::size_t k = 1; k < n; ++k)
      {
        const double f = double(k) / (n - 1);
        v[k]           = logarithmic ? a * std::pow(b / a, f) : a + (b - a) * f;
      }
    return v;
  }

  RheologyTable
  closed_form_table(const RheologyCoefficients &c,
                    std::vector<double>         I_axis,
                    std::vector<double>         eta_axis,
                    double                      relative_error)
  {
    RheologyTable table(I_axis, eta_axis, 1);
    // q/p of the law depends on (I, eta) only: unit grains, p = fc/(eta d).
    RheologyParameters prm{{1, 1, 1}, c, {}};
    const auto         cohesive = create_rheology("cohesive mu(I)", prm);
    prm.grains.adhesion_force   = 0;
    const auto            dry   = create_rheology("cohesive mu(I)", prm);
    std::vector<Estimate> cohesion;
    for (std::size_t i = 0; i < I_axis.size(); ++i)
      for (std::size_t j = 0; j < eta_axis.size(); ++j)
        {
          const double eta = eta_axis[j], p = eta > 0 ? 1 / eta : 1;
          const auto   s =
            (eta > 0 ? cohesive : dry)->at_inertial_number(I_axis[i], p);
          auto estimate = [&](double v) {
            return Estimate{v, relative_error * v, relative_error * v};
          };
          RunRecord r;
          r.key                       = {i, j, 0};
          r.target_inertial_number    = I_axis[i];
          r.target_adhesion_index     = eta;
          r.status                    = CellStatus::ok;
          r.steady_records            = 1;
          r.values["q_over_p"]        = estimate(s.shear_stress / p);
          r.values["inertial_number"] = {I_axis[i], 0, 0};
          r.values["adhesion_index"]  = {eta, 0, 0};
          table.add_run(r);
          cohesion.push_back(estimate(s.cohesion / p));
        }
    table.set_cohesion(std::move(cohesion));
    const std::string why =
      "closed form the table was generated from (not fitted)";
    table.set_fits(
      {{"mu_of_I",
        true,
        why,
        {{"mu1", c.mu1, 0}, {"mu2", c.mu2, 0}, {"I0", c.I0, 0}},
        0,
        I_axis.size()},
       {"cohesion",
        true,
        why,
        {{"k0", c.k0, 0}, {"beta", c.beta, 0}, {"alpha", c.alpha, 0}},
        0,
        table.n_cells()}});
    std::ostringstream prov;
    prov << "# NOT DEM data: the closed-form 'cohesive mu(I)' law (paper eqs. "
            "4, 6-8) evaluated at the grid points by "
            "coupling::closed_form_table, relative standard error "
         << relative_error << "\n"
         << "mu1 = " << c.mu1 << "\nmu2 = " << c.mu2 << "\nI0 = " << c.I0
         << "\nk0 = " << c.k0 << "\nbeta = " << c.beta
         << "\nalpha = " << c.alpha << "\n";
    table.provenance.campaign_parameters = prov.str();
    table.provenance.code_version        = code_version();
    table.provenance.git_revision        = git_revision();
    table.provenance.created             = utc_now();
    return table;
  }
} // namespace cohflow::coupling
