#include <dem/statistics.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace cohflow::dem
{
  namespace
  {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();

    // Population variance (divisor n) and lag-1 autocovariance about @p mu.
    std::pair<double, double>
    variance_and_lag1(const std::vector<double> &x, double mu)
    {
      double s = 0, gamma = 0;
      for (std::size_t t = 0; t < x.size(); ++t)
        {
          s += (x[t] - mu) * (x[t] - mu);
          if (t + 1 < x.size())
            gamma += (x[t] - mu) * (x[t + 1] - mu);
        }
      return {s / x.size(), gamma / x.size()};
    }

    std::vector<double>
    pair_averages(const std::vector<double> &x)
    {
      std::vector<double> y(x.size() / 2);
      for (std::size_t t = 0; t < y.size(); ++t)
        y[t] = 0.5 * (x[2 * t] + x[2 * t + 1]);
      return y;
    }
  } // namespace

  double
  mean(const std::vector<double> &x)
  {
    if (x.empty())
      return nan;
    return std::accumulate(x.begin(), x.end(), 0.0) / x.size();
  }

  double
  standard_deviation(const std::vector<double> &x)
  {
    if (x.size() < 2)
      return 0;
    const double mu = mean(x);
    double       s  = 0;
    for (const double v : x)
      s += (v - mu) * (v - mu);
    return std::sqrt(s / (x.size() - 1));
  }

  double
  chi_squared_quantile_99(unsigned int dof)
  {
    constexpr double z = 2.3263478740408408; // standard normal 99% quantile
    const double     k = dof;
    const double     c = 2.0 / (9.0 * k);
    return k * std::pow(1.0 - c + z * std::sqrt(c), 3);
  }

  BlockingResult
  blocking_standard_error(const std::vector<double> &x)
  {
    BlockingResult result;
    if (x.size() < 4)
      {
        result.standard_error =
          x.size() < 2 ? nan : standard_deviation(x) / std::sqrt(x.size());
        result.n_used = x.size();
        return result;
      }
    const auto levels = static_cast<unsigned int>(std::log2(x.size()));
    result.n_levels   = levels;
    result.n_used     = std::size_t(1) << levels;
    std::vector<double> blocks(x.end() - result.n_used, x.end());
    const double        mu = mean(blocks);

    std::vector<double> s(levels), m(levels), rho(levels);
    for (unsigned int j = 0; j < levels; ++j)
      {
        const auto [variance, gamma] = variance_and_lag1(blocks, mu);
        s[j]                         = variance;
        rho[j]                       = variance > 0 ? gamma / variance : 0.0;
        m[j]                         = variance > 0 ?
                                         blocks.size() * (gamma / variance) * (gamma / variance) :
                                         0.0;
        blocks                       = pair_averages(blocks);
      }
    // Constant up to round-off: nothing to correlate.
    if (!(s[0] > 1e-24 * mu * mu))
      {
        result.converged      = true;
        result.standard_error = std::sqrt(s[0] / result.n_used);
        return result;
      }
    const auto n_at = [&](unsigned int j) {
      return double(std::size_t(1) << (levels - j));
    };
    double tail = 0; // sum_{j >= k} M_j, built from the top level down
    std::vector<double> tails(levels);
    for (unsigned int j = levels; j-- > 0;)
      tails[j] = (tail += m[j]);
    // The top level (2 blocks) always passes, so a level is always found.
    result.level = levels - 1;
    for (unsigned int k = 0; k < levels; ++k)
      if (tails[k] < chi_squared_quantile_99(levels - k))
        {
          result.level = k;
          break;
        }
    // The test has little power with few blocks and passes while the
    // blocks are still correlated (bias -10% to -35% on AR(1) series with
    // 16 to 100 correlation times); correct for the remaining lag-1
    // correlation as for an AR(1) series of blocks.
    const double r   = std::clamp(rho[result.level], 0.0, 0.9);
    result.lag1      = rho[result.level];
    result.converged = n_at(result.level) >= 16 && r < 0.5;
    result.standard_error =
      std::sqrt(s[result.level] / n_at(result.level) * (1 + r) / (1 - r));
    result.effective_samples =
      s[0] / (result.standard_error * result.standard_error);
    return result;
  }

  std::size_t
  mser_truncation(const std::vector<double> &x, std::size_t batch)
  {
    if (batch == 0)
      throw std::invalid_argument("MSER needs a positive batch size");
    const std::size_t   m = x.size() / batch;
    std::vector<double> b(m);
    for (std::size_t i = 0; i < m; ++i)
      b[i] = std::accumulate(x.begin() + i * batch,
                             x.begin() + (i + 1) * batch,
                             0.0) /
             batch;
    // Suffix sums give every truncation's statistic in O(m).
    double      sum = 0, sum2 = 0, best = std::numeric_limits<double>::max();
    std::size_t best_d = 0;
    std::vector<double> score(m);
    for (std::size_t i = m; i-- > 0;)
      {
        sum += b[i];
        sum2 += b[i] * b[i];
        const double count = m - i;
        score[i]           = (sum2 - sum * sum / count) / (count * count);
      }
    for (std::size_t d = 0; d <= m / 2 && d < m; ++d)
      if (score[d] < best)
        {
          best   = score[d];
          best_d = d;
        }
    return best_d * batch;
  }

  SteadyWindow
  steady_window(const std::vector<double>              &strain,
                const std::vector<std::vector<double>> &series,
                double                                  transient_strain,
                std::size_t                             min_records)
  {
    constexpr std::size_t batch = 5;
    SteadyWindow          w;
    const auto            after =
      std::lower_bound(strain.begin(), strain.end(), transient_strain);
    const std::size_t start = after - strain.begin();
    const std::size_t left  = strain.size() - start;
    std::size_t       cut   = 0;
    bool              drift = false;
    for (const auto &x : series)
      {
        const std::size_t d = mser_truncation(window(x, start, left), batch);
        cut                 = std::max(cut, d);
        drift = drift || (left / batch > 1 && d == (left / batch) / 2 * batch);
      }
    w.first   = start + cut;
    w.n       = strain.size() - w.first;
    w.reached = !drift && w.n >= min_records;
    return w;
  }

  SeriesStatistics
  describe(const std::vector<double> &x)
  {
    SeriesStatistics s;
    s.n                    = x.size();
    s.mean                 = mean(x);
    s.std                  = standard_deviation(x);
    const BlockingResult b = blocking_standard_error(x);
    s.standard_error       = b.standard_error;
    s.error_converged      = b.converged;
    return s;
  }

  SeriesStatistics
  ratio_of_means(const std::vector<double> &num, const std::vector<double> &den)
  {
    if (num.size() != den.size())
      throw std::invalid_argument("ratio_of_means: series of unequal length");
    const double        den_mean = mean(den);
    const double        r        = mean(num) / den_mean;
    std::vector<double> linear(num.size()), ratio(num.size());
    for (std::size_t t = 0; t < num.size(); ++t)
      {
        linear[t] = (num[t] - r * den[t]) / den_mean;
        ratio[t]  = num[t] / den[t];
      }
    SeriesStatistics s = describe(linear);
    s.mean             = r;
    s.std              = standard_deviation(ratio);
    return s;
  }

  std::vector<double>
  window(const std::vector<double> &x, std::size_t first, std::size_t n)
  {
    if (first > x.size() || n > x.size() - first)
      throw std::out_of_range("window beyond the end of the series");
    return {x.begin() + first, x.begin() + first + n};
  }
} // namespace cohflow::dem
