#pragma once

// Statistics of time series of records: mean, standard deviation over
// records (what the paper's error bars show), a standard error of the mean
// that accounts for time correlation (Flyvbjerg-Petersen blocking with
// Jonsson's automatic choice of the blocking level), steady-state detection
// (a stated transient plus MSER-5) and the ratio of two means with its
// standard error.

#include <cstddef>
#include <vector>

namespace cohflow::dem
{
  double
  mean(const std::vector<double> &x);

  /// Sample standard deviation (divisor n - 1); 0 for fewer than 2 values.
  double
  standard_deviation(const std::vector<double> &x);

  /// Flyvbjerg & Petersen, J. Chem. Phys. 91, 461 (1989): average
  /// neighbouring pairs repeatedly; once blocks are longer than the
  /// correlation time, s_k^2 / n_k estimates the variance of the mean. The
  /// level k is chosen by Jonsson's test, Phys. Rev. E 98, 043304 (2018):
  /// the smallest k for which sum_{j>=k} n_j (gamma_j / s_j^2)^2 (gamma_j the
  /// lag-1 autocovariance at level j) is below the 99% quantile of
  /// chi^2(levels - k), i.e. the blocks look uncorrelated. That test passes
  /// too early on short series, so the level-k variance is multiplied by
  /// (1 + rho_k)/(1 - rho_k), rho_k the blocks' lag-1 autocorrelation
  /// clamped to [0, 0.9] (an AR(1) model of the blocks). On AR(1) series
  /// of 85 to 800 correlation times this is unbiased within 3% (300-seed
  /// study, rms error 8-18%); Jonsson's level alone is 10-20% low.
  struct BlockingResult
  {
    double       standard_error = 0;
    unsigned int level          = 0; ///< blocks of 2^level records
    unsigned int n_levels       = 0;
    /// Lag-1 autocorrelation of the blocks at the chosen level.
    double lag1 = 0;
    /// False when the chosen level has fewer than 16 blocks or its blocks
    /// still have a lag-1 autocorrelation >= 0.5: the series is too short
    /// for its correlation time (the error is then likely too small) and
    /// the run should be longer. Also false for fewer than 4 records.
    bool converged = false;
    /// Number of records used: the last 2^m of the series (the earliest
    /// are dropped, they are the closest to the transient).
    std::size_t n_used = 0;
    /// Variance of one record over the squared standard error: the number
    /// of independent samples the series is worth.
    double effective_samples = 0;
  };

  BlockingResult
  blocking_standard_error(const std::vector<double> &x);

  /// 99% quantile of chi^2 with @p dof degrees of freedom (Wilson-Hilferty
  /// approximation, relative error below 1% for dof >= 1).
  double
  chi_squared_quantile_99(unsigned int dof);

  /// MSER-m truncation (White 1997; Franklin & White 2008): with batch
  /// means of @p batch records, the number of leading records d that
  /// minimises the variance of the remaining batch means divided by their
  /// count squared, searched over the first half of the series.
  std::size_t
  mser_truncation(const std::vector<double> &x, std::size_t batch = 5);

  /// Where the steady state starts: the first record whose strain is at
  /// least @p transient_strain and that every series' MSER-5 truncation
  /// (applied to the records after the transient) has also passed.
  struct SteadyWindow
  {
    std::size_t first = 0; ///< index of the first steady record
    std::size_t n     = 0; ///< number of steady records
    /// False when an MSER truncation fell at the end of its search range
    /// (half the series: the series still drifts) or fewer than
    /// min_records remain.
    bool reached = false;
  };

  SteadyWindow
  steady_window(const std::vector<double>              &strain,
                const std::vector<std::vector<double>> &series,
                double                                  transient_strain,
                std::size_t                             min_records = 32);

  /// Mean, std over records and blocked standard error of one series.
  struct SeriesStatistics
  {
    double      mean            = 0;
    double      std             = 0;
    double      standard_error  = 0;
    bool        error_converged = false;
    std::size_t n               = 0;
  };

  SeriesStatistics
  describe(const std::vector<double> &x);

  /// R = mean(num) / mean(den) (a ratio of time averages); its standard
  /// error by the delta method: the blocked error of the series
  /// (num_t - R den_t) / mean(den). std is that of the per-record ratio
  /// num_t / den_t (the spread a reader sees record to record).
  SeriesStatistics
  ratio_of_means(const std::vector<double> &num,
                 const std::vector<double> &den);

  /// The records [first, first + n) of @p x.
  std::vector<double>
  window(const std::vector<double> &x, std::size_t first, std::size_t n);
} // namespace cohflow::dem
