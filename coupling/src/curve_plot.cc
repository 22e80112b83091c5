#include <coupling/curve_plot.h>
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
    /// One gnuplot data block per curve (x y dx dy), blank-line separated.
    std::string
    data_blocks(const CurvePlot &plot)
    {
      std::ostringstream out;
      out << std::setprecision(10);
      for (const auto &c : plot.curves)
        {
          out << "# " << c.title << ": x y x_error y_error label\n";
          for (std::size_t k = 0; k < c.x.size(); ++k)
            {
              const double dx = k < c.x_error.size() ? c.x_error[k] : 0;
              const double dy = k < c.y_error.size() ? c.y_error[k] : 0;
              if (std::isfinite(c.x[k]) && std::isfinite(c.y[k]))
                out << c.x[k] << ' ' << c.y[k] << ' '
                    << (std::isfinite(dx) ? dx : 0) << ' '
                    << (std::isfinite(dy) ? dy : 0) << " \""
                    << (k < c.labels.size() ? c.labels[k] : "") << "\"\n";
            }
          out << "\n\n";
        }
      return out.str();
    }

    /// A log axis over less than a decade has no tics to read: such data
    /// get a linear one.
    bool
    spans_a_decade(const CurvePlot &plot, std::vector<double> PlotCurve::*axis)
    {
      double lo = std::numeric_limits<double>::infinity(), hi = 0;
      for (const auto &c : plot.curves)
        for (const double x : c.*axis)
          if (std::isfinite(x) && x > 0)
            {
              lo = std::min(lo, x);
              hi = std::max(hi, x);
            }
      return hi > 10 * lo;
    }

    std::string
    style(const PlotCurve &c)
    {
      const std::string colour = " lc '" + c.colour + "'";
      if (!c.x_error.empty())
        return "using 1:2:3 with xerrorbars pt 7 ps 0.6" + colour;
      if (!c.y_error.empty())
        return "using 1:2:4 with yerrorbars pt 7 ps 0.6" + colour;
      return c.line ? "using 1:2 with lines lw 2" + colour :
                      "using 1:2 with points pt 7 ps 0.6" + colour;
    }

    std::string
    script(const CurvePlot &plot, const std::string &data)
    {
      std::ostringstream out;
      out << std::setprecision(10)
          << "# Written by cohflow (coupling/curve_plot.cc); gnuplot -e "
             "\"outfile='x.png'\" this.gp\n"
          // Titles are names (sigma_xy, file paths): no enhanced-text
          // subscripts.
          << "set terminal pngcairo size 800,800 font ',11' noenhanced\n"
          << "set output outfile\n"
          << "set title \"" << plot.title << "\"\n"
          << "set xlabel '" << plot.x_label << "'\nset ylabel '" << plot.y_label
          << "'\nset grid\nset key " << plot.key << "\n";
      if (plot.log_x && spans_a_decade(plot, &PlotCurve::x))
        out << "set logscale x\n";
      if (plot.log_y && spans_a_decade(plot, &PlotCurve::y))
        out << "set logscale y\nset format y '%.0e'\n"
            // Points at the data's extremes stay off the border.
            << "set offsets graph 0.05, graph 0.2, graph 0.05, graph 0.05\n";
      if (plot.shaded_y)
        out << "set object 1 rect from graph 0, first " << plot.shaded_y->first
            << " to graph 1, first " << plot.shaded_y->second
            << " fc rgb 'gray85' fs solid 0.6 noborder behind\n"
            << "set label 1 '" << plot.shaded_label << "' at graph 0.6, first "
            << 0.5 * (plot.shaded_y->first + plot.shaded_y->second)
            << " tc 'gray30'\n";
      for (std::size_t k = 0; k < plot.y_marks.size(); ++k)
        out << "set arrow from graph 0, first " << plot.y_marks[k]
            << " to graph 1, first " << plot.y_marks[k]
            << " nohead dt 2 lc 'gray40'\n";
      out << "plot ";
      for (std::size_t k = 0; k < plot.curves.size(); ++k)
        out << (k ? ", \\\n     " : "") << "'" << data << "' index " << k << " "
            << style(plot.curves[k]) << " title \"" << plot.curves[k].title
            << "\""
            << (plot.curves[k].labels.empty() ?
                  "" :
                  ", \\\n     '" + data + "' index " + std::to_string(k) +
                    " using 1:2:5 with labels left offset char 0.6,0.4 "
                    "font ',8' tc 'gray20' notitle");
      out << "\n";
      return out.str();
    }
  } // namespace

  std::string
  write_curve_plot(const std::filesystem::path &png,
                   const CurvePlot             &plot,
                   const std::string           &gnuplot)
  {
    return write_gnuplot_figure(
      png,
      data_blocks(plot),
      [&](const std::string &data) { return script(plot, data); },
      gnuplot);
  }
} // namespace cohflow::coupling
