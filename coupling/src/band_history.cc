#include <coupling/band_history.h>
#include <coupling/gnuplot.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

namespace cohflow::coupling
{
  namespace
  {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();

    /// One window's profile: per bin the solid-weighted mean y and v_x of
    /// records [first, last); bins without solid have weight 0.
    struct WindowProfile
    {
      std::vector<double> y, vx, weight;
    };

    WindowProfile
    average(const ShearTimeSeries &s, std::size_t first, std::size_t last)
    {
      const std::size_t n = s.n_bins();
      WindowProfile     p{std::vector<double>(n),
                      std::vector<double>(n),
                      std::vector<double>(n)};
      for (std::size_t r = first; r < last; ++r)
        for (std::size_t b = 0; b < n; ++b)
          {
            const double w = s.profile_weight()[r * n + b];
            p.y[b] += w * s.profile_y()[r * n + b];
            p.vx[b] += w * s.profile_vx()[r * n + b];
            p.weight[b] += w;
          }
      for (std::size_t b = 0; b < n; ++b)
        if (p.weight[b] > 0)
          {
            p.y[b] /= p.weight[b];
            p.vx[b] /= p.weight[b];
          }
      return p;
    }

    /// Local rates (centred differences), normalized by their mean, and
    /// the window's measures.
    BandWindow
    measure(const WindowProfile &p, std::vector<double> &rate)
    {
      const std::size_t n = p.y.size();
      rate.assign(n, nan);
      double sum   = 0;
      int    count = 0;
      for (std::size_t b = 1; b + 1 < n; ++b)
        if (p.weight[b - 1] > 0 && p.weight[b] > 0 && p.weight[b + 1] > 0 &&
            p.y[b + 1] > p.y[b - 1])
          {
            rate[b] = (p.vx[b + 1] - p.vx[b - 1]) / (p.y[b + 1] - p.y[b - 1]);
            sum += rate[b];
            ++count;
          }
      BandWindow w;
      if (count == 0 || !(sum > 0))
        return w;
      const double mean = sum / count;
      double       top  = -std::numeric_limits<double>::infinity();
      for (std::size_t b = 0; b < n; ++b)
        if (!std::isnan(rate[b]))
          {
            rate[b] /= mean;
            if (rate[b] > top)
              {
                top           = rate[b];
                w.peak_height = (b + 0.5) / n;
              }
          }
      int strong = 0;
      for (const double r : rate)
        strong += !std::isnan(r) && r >= 0.5 * top;
      w.localization     = top;
      w.sheared_fraction = double(strong) / count;
      return w;
    }

    std::string
    script(const std::string &title, const std::string &data, double xmax)
    {
      std::ostringstream out;
      out << "# Written by cohflow (coupling/band_history.cc); gnuplot -e "
             "\"outfile='x.png'\" this.gp\n"
          << "set terminal pngcairo size 900,800 font ',11'\n"
          << "set output outfile\n"
          << "set multiplot layout 2,1 title \"" << title << "\"\n"
          << "set lmargin 10; set rmargin 14\n"
          << "set xrange [0:" << xmax << "]\n"
          << "set title 'local shear rate / mean rate of the window'\n"
          << "set ylabel 'height / gap'\nset yrange [0:1]\n"
          << "set cbrange [0:3]\nset palette defined (0 'white', 1 "
             "'#9ecae1', 2 '#3182bd', 3 '#08306b')\n"
          << "plot '" << data << "' index 0 using 1:2:3 with image notitle\n"
          << "set title 'localization: largest local rate / mean (1: "
             "linear); sheared fraction of the gap'\n"
          << "set xlabel 'strain'\nset ylabel ''\nset yrange [0:*]\n"
          << "set grid\nset key below\n"
          << "plot '" << data
          << "' index 1 using 1:2 with linespoints pt 7 ps 0.5 lc 'red' "
             "title 'largest / mean rate', \\\n"
          << "     '' index 1 using 1:4 with linespoints pt 5 ps 0.5 lc "
             "'blue' title 'fraction of the gap at >= half the largest "
             "rate'\n"
          << "unset multiplot\n";
      return out.str();
    }
  } // namespace

  BandHistory
  band_history(const ShearTimeSeries &series, const double window_strain)
  {
    BandHistory h;
    h.n_bins = series.n_bins();
    if (h.n_bins < 3 || series.size() == 0 || !series.has("strain"))
      return h;
    const auto &strain = series.column("strain");
    std::size_t first  = 0;
    for (std::size_t r = 1; r <= series.size(); ++r)
      if (r == series.size() || strain[r] - strain[first] >= window_strain)
        {
          std::vector<double> rate;
          BandWindow          w = measure(average(series, first, r), rate);
          w.strain              = 0.5 * (strain[first] + strain[r - 1]);
          h.windows.push_back(w);
          h.rate.push_back(std::move(rate));
          first = r;
        }
    return h;
  }

  std::string
  write_band_history_plot(const std::filesystem::path &png,
                          const BandHistory           &history,
                          const std::string           &title,
                          const std::string           &gnuplot)
  {
    std::ostringstream out;
    out << std::setprecision(6)
        << "# block 0: strain  height/gap  local rate/mean (nan: no solid)\n";
    for (std::size_t k = 0; k < history.windows.size(); ++k)
      {
        for (std::size_t b = 0; b < history.n_bins; ++b)
          out << history.windows[k].strain << ' ' << (b + 0.5) / history.n_bins
              << ' ' << history.rate[k][b] << '\n';
        out << '\n';
      }
    out << "\n# block 1: strain  localization  peak_height  "
           "sheared_fraction\n";
    for (const auto &w : history.windows)
      out << w.strain << ' ' << w.localization << ' ' << w.peak_height << ' '
          << w.sheared_fraction << '\n';
    // The last window's far edge (windows are equally wide in records).
    const auto  &windows = history.windows;
    const double xmax =
      windows.empty() ?
        1 :
      windows.size() == 1 ?
        windows.back().strain + 0.5 :
        1.5 * windows.back().strain - 0.5 * windows[windows.size() - 2].strain;
    return write_gnuplot_figure(
      png,
      out.str(),
      [&](const std::string &data) { return script(title, data, xmax); },
      gnuplot);
  }
} // namespace cohflow::coupling
