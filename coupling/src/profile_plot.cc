#include <coupling/gnuplot.h>
#include <coupling/profile_plot.h>

#include <iomanip>
#include <sstream>

namespace cohflow::coupling
{
  namespace
  {
    std::string
    script(const ShearSummary &s,
           const std::string  &title,
           const std::string  &data)
    {
      const auto        &fit = s.profile_fit;
      const auto        &cv  = s.control_volume;
      std::ostringstream out;
      out << std::setprecision(10);
      out << "# Written by cohflow (coupling/profile_plot.cc); gnuplot -e "
             "\"outfile='x.png'\" this.gp\n"
          << "set terminal pngcairo size 700,800 font ',11'\n"
          << "set output outfile\n"
          << "set title \"" << title << "\\nR^2 = " << std::setprecision(4)
          << s.band.r_squared << ", local slope ratio " << s.band.slope_ratio
          << ": " << (s.band.shear_band ? "SHEAR BAND" : "linear") << "\"\n"
          << std::setprecision(10)
          << "set xlabel 'v_x  [d/t_0]'\nset ylabel 'y  [d]'\n"
          << "set grid\nset key bottom right\n"
          << "cv_lo = " << cv.y_min << "; cv_hi = " << cv.y_max << "\n"
          << "a = " << fit.slope << "; b = " << fit.intercept << "\n"
          << "set arrow from graph 0, first cv_lo to graph 1, first cv_lo "
             "nohead dt 2 lc 'gray40'\n"
          << "set arrow from graph 0, first cv_hi to graph 1, first cv_hi "
             "nohead dt 2 lc 'gray40'\n"
          << "set label 'control volume' at graph 0.02, first cv_hi "
             "offset 0,0.6 tc 'gray40'\n"
          << "set parametric\nset trange [cv_lo:cv_hi]\n"
          << "plot '" << data
          << "' using 2:1 with linespoints pt 7 ps 0.8 lc 'blue' "
             "title 'time-averaged v_x(y)', \\\n"
          << "     a*t + b, t with lines lw 2 lc 'red' "
             "title sprintf('fit in the control volume: slope %.4g', a)\n";
      return out.str();
    }
  } // namespace

  std::string
  profile_plot_data(const ShearSummary &summary)
  {
    const auto        &p = summary.profile;
    std::ostringstream out;
    out << std::setprecision(10) << "# y  v_x  solid_area\n";
    for (std::size_t k = 0; k < p.y.size(); ++k)
      if (p.weight[k] > 0)
        out << p.y[k] << ' ' << p.vx[k] << ' ' << p.weight[k] << '\n';
    return out.str();
  }

  std::string
  write_profile_plot(const std::filesystem::path &png,
                     const ShearSummary          &summary,
                     const std::string           &title,
                     const std::string           &gnuplot)
  {
    return write_gnuplot_figure(
      png,
      profile_plot_data(summary),
      [&](const std::string &data) { return script(summary, title, data); },
      gnuplot);
  }
} // namespace cohflow::coupling
