#include <coupling/shear_run.h>
#include <dem/binary_io.h>

#include <algorithm>
#include <cmath>
#include <istream>
#include <ostream>
#include <stdexcept>

namespace cohflow::coupling
{
  namespace
  {
    constexpr const char *checkpoint_tag = "cohflow shear time series v1";

    // Columns that are coordinates of a record, not measured quantities.
    bool
    is_coordinate(const std::string &name)
    {
      return name == "time" || name == "strain";
    }

    // The quantities whose error bars a user reads; the others (geometry,
    // solver statistics) do not decide whether the run was long enough.
    bool
    is_key_quantity(const std::string &name)
    {
      for (const char *key : {"q_over_p",
                              "p",
                              "packing_fraction",
                              "coordination",
                              "anisotropy",
                              "shear_rate"})
        if (name == key)
          return true;
      return false;
    }
  } // namespace

  NamedValues
  record_columns(double strain, const dem::CellMeasurement &m)
  {
    return {{"time", m.time},
            {"strain", strain},
            {"sigma_xx", m.stress(0, 0)},
            {"sigma_xy", m.stress(0, 1)},
            {"sigma_yx", m.stress(1, 0)},
            {"sigma_yy", m.stress(1, 1)},
            {"p", m.invariants.p},
            {"q", m.invariants.q},
            {"q_over_p", m.invariants.ratio()},
            // The shear over the normal stress on the shear planes, per
            // record (its blocked error then carries their covariance):
            // what a 1D flow balances (docs/verify.md).
            {"tau_over_sigma_yy", -m.stress(0, 1) / m.stress(1, 1)},
            {"packing_fraction", m.packing_fraction},
            {"coordination", m.connectivity.coordination},
            {"floating_fraction", m.connectivity.floating_fraction},
            {"coordination_interval", m.interval_connectivity.coordination},
            {"floating_fraction_interval",
             m.interval_connectivity.floating_fraction},
            {"anisotropy", m.fabric.anisotropy},
            {"anisotropy_direction", m.fabric.direction},
            {"shear_rate", m.profile_fit.slope},
            {"inertial_number", m.inertial_number},
            {"adhesion_index", m.adhesion_index},
            {"profile_r_squared", m.profile_fit.r_squared},
            {"gap_height", m.gap.height()},
            {"cv_y_min", m.control_volume.y_min},
            {"cv_y_max", m.control_volume.y_max}};
  }

  void
  ShearTimeSeries::append(const NamedValues          &values,
                          const dem::CellMeasurement &m)
  {
    if (n_records == 0)
      {
        for (const auto &[name, value] : values)
          column_names.push_back(name);
        columns.resize(values.size());
        bins = m.profile.y.size();
      }
    if (values.size() != column_names.size() || m.profile.y.size() != bins)
      throw std::invalid_argument(
        "ShearTimeSeries: a record with other columns or bins");
    for (std::size_t c = 0; c < values.size(); ++c)
      {
        if (values[c].first != column_names[c])
          throw std::invalid_argument("ShearTimeSeries: column '" +
                                      values[c].first + "' where '" +
                                      column_names[c] + "' was expected");
        columns[c].push_back(values[c].second);
      }
    y.insert(y.end(), m.profile.y.begin(), m.profile.y.end());
    vx.insert(vx.end(), m.profile.vx.begin(), m.profile.vx.end());
    weight.insert(weight.end(),
                  m.profile.weight.begin(),
                  m.profile.weight.end());
    ++n_records;
  }

  bool
  ShearTimeSeries::has(const std::string &name) const
  {
    return std::find(column_names.begin(), column_names.end(), name) !=
           column_names.end();
  }

  const std::vector<double> &
  ShearTimeSeries::column(const std::string &name) const
  {
    const auto it = std::find(column_names.begin(), column_names.end(), name);
    if (it == column_names.end())
      throw std::out_of_range("the shear time series has no column '" + name +
                              "'");
    return columns[it - column_names.begin()];
  }

  void
  ShearTimeSeries::save(std::ostream &out) const
  {
    using namespace dem::binary;
    write_tag(out, checkpoint_tag);
    write(out, std::uint64_t(n_records));
    write(out, std::uint64_t(bins));
    write(out, std::uint64_t(column_names.size()));
    for (std::size_t c = 0; c < column_names.size(); ++c)
      {
        write(out, column_names[c]);
        write(out, columns[c]);
      }
    write(out, y);
    write(out, vx);
    write(out, weight);
  }

  void
  ShearTimeSeries::load(std::istream &in)
  {
    using namespace dem::binary;
    expect_tag(in, checkpoint_tag);
    std::uint64_t records = 0, n_bins = 0, n_columns = 0;
    read(in, records);
    read(in, n_bins);
    read(in, n_columns);
    std::vector<std::string>         names(n_columns);
    std::vector<std::vector<double>> data(n_columns);
    for (std::size_t c = 0; c < n_columns; ++c)
      {
        read(in, names[c]);
        read(in, data[c]);
      }
    std::vector<double> py, pvx, pw;
    read(in, py);
    read(in, pvx);
    read(in, pw);
    *this = from_arrays(std::move(names),
                        std::move(data),
                        n_bins,
                        std::move(py),
                        std::move(pvx),
                        std::move(pw));
    if (n_records != records)
      throw std::runtime_error("checkpoint: inconsistent record count");
  }

  ShearTimeSeries
  ShearTimeSeries::from_arrays(std::vector<std::string>         names,
                               std::vector<std::vector<double>> data,
                               std::size_t                      n_bins,
                               std::vector<double>              profile_y,
                               std::vector<double>              profile_vx,
                               std::vector<double>              profile_weight)
  {
    ShearTimeSeries s;
    s.n_records = data.empty() ? 0 : data.front().size();
    for (const auto &c : data)
      if (c.size() != s.n_records)
        throw std::invalid_argument("shear time series: ragged columns");
    const std::size_t n_values = s.n_records * n_bins;
    if (names.size() != data.size() || profile_y.size() != n_values ||
        profile_vx.size() != n_values || profile_weight.size() != n_values)
      throw std::invalid_argument("shear time series: inconsistent arrays");
    s.bins         = n_bins;
    s.column_names = std::move(names);
    s.columns      = std::move(data);
    s.y            = std::move(profile_y);
    s.vx           = std::move(profile_vx);
    s.weight       = std::move(profile_weight);
    return s;
  }

  bool
  ShearTimeSeries::operator==(const ShearTimeSeries &o) const
  {
    return n_records == o.n_records && bins == o.bins &&
           column_names == o.column_names && columns == o.columns && y == o.y &&
           vx == o.vx && weight == o.weight;
  }

  const dem::SeriesStatistics &
  ShearSummary::operator[](const std::string &name) const
  {
    for (const auto &q : quantities)
      if (q.name == name)
        return q.stats;
    throw std::out_of_range("the shear summary has no quantity '" + name + "'");
  }

  std::vector<std::string>
  ShearSummary::warnings() const
  {
    std::vector<std::string> w;
    if (!steady.reached)
      w.push_back("steady state not reached (drifting series or fewer "
                  "steady records than required): run longer");
    if (band.shear_band)
      w.push_back("shear band: the mean velocity profile is not linear "
                  "(R^2 = " +
                  std::to_string(band.r_squared) + ", local slope ratio " +
                  std::to_string(band.slope_ratio) +
                  "); the averages are not those of homogeneous shear");
    if (!errors_converged)
      w.push_back("standard errors not converged (series short for its "
                  "correlation time): they are likely too small");
    if (nlgs_steps_not_converged > 0)
      w.push_back(std::to_string(nlgs_steps_not_converged) +
                  " time steps in the steady window ended with an "
                  "unconverged NLGS solve");
    return w;
  }

  namespace
  {
    // Time average over records [first, first + n) of the profile, weighted
    // by the solid area of each bin, and the mean bin centres.
    dem::VelocityProfile
    mean_profile(const ShearTimeSeries &s, std::size_t first, std::size_t n)
    {
      const std::size_t    bins = s.n_bins();
      dem::VelocityProfile p;
      p.y.assign(bins, 0.0);
      p.vx.assign(bins, 0.0);
      p.weight.assign(bins, 0.0);
      for (std::size_t r = first; r < first + n; ++r)
        for (std::size_t b = 0; b < bins; ++b)
          {
            const std::size_t k = r * bins + b;
            p.y[b] += s.profile_y()[k] / n;
            p.vx[b] += s.profile_weight()[k] * s.profile_vx()[k];
            p.weight[b] += s.profile_weight()[k] / n;
          }
      for (std::size_t b = 0; b < bins; ++b)
        if (p.weight[b] > 0)
          p.vx[b] /= p.weight[b] * n;
      return p;
    }

    // q/p of the time-averaged stress tensor.
    double
    ratio_of_mean_stress(const ShearTimeSeries &s,
                         std::size_t            first,
                         std::size_t            n)
    {
      Eigen::Matrix2d sigma;
      sigma << dem::mean(dem::window(s.column("sigma_xx"), first, n)),
        dem::mean(dem::window(s.column("sigma_xy"), first, n)),
        dem::mean(dem::window(s.column("sigma_yx"), first, n)),
        dem::mean(dem::window(s.column("sigma_yy"), first, n));
      return dem::invariants(sigma).ratio();
    }
  } // namespace

  ShearSummary
  summarize(const ShearTimeSeries &series, const SummaryRules &rules)
  {
    if (series.size() == 0)
      throw std::invalid_argument("no records to summarize");
    ShearSummary summary;
    summary.steady          = dem::steady_window(series.column("strain"),
                                        {series.column("q_over_p"),
                                                  series.column("packing_fraction")},
                                        rules.transient_strain,
                                        rules.min_records);
    const std::size_t first = summary.steady.first, n = summary.steady.n;
    if (n == 0)
      {
        summary.steady_strain_start = series.column("strain").back();
        return summary;
      }
    summary.steady_strain_start = series.column("strain")[first];

    summary.errors_converged = true;
    for (const auto &name : series.names())
      {
        if (is_coordinate(name))
          continue;
        const auto            x = dem::window(series.column(name), first, n);
        dem::SeriesStatistics stats =
          name == "q_over_p" ?
            dem::ratio_of_means(dem::window(series.column("q"), first, n),
                                dem::window(series.column("p"), first, n)) :
            dem::describe(x);
        if (name == "q_over_p")
          summary.q_over_p_mean_of_ratios = dem::mean(x);
        if (name == "nlgs_steps_not_converged")
          summary.nlgs_steps_not_converged =
            std::uint64_t(std::llround(stats.mean * n));
        if (is_key_quantity(name))
          summary.errors_converged =
            summary.errors_converged && stats.error_converged;
        summary.quantities.push_back({name, stats});
      }
    summary.q_over_p_of_mean_stress = ratio_of_mean_stress(series, first, n);

    summary.profile        = mean_profile(series, first, n);
    summary.control_volume = {
      dem::mean(dem::window(series.column("cv_y_min"), first, n)),
      dem::mean(dem::window(series.column("cv_y_max"), first, n))};
    summary.profile_fit =
      dem::fit_profile(summary.profile, summary.control_volume);
    summary.band = dem::detect_shear_band(summary.profile,
                                          summary.control_volume,
                                          rules.band);
    return summary;
  }
} // namespace cohflow::coupling
