#include <coupling/accuracy_study.h>
#include <coupling/curve_plot.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numeric>
#include <sstream>

namespace cohflow::coupling
{
  PointError
  error_against(const MeasuredValue &point, const MeasuredValue &reference)
  {
    const double scale = std::abs(reference.value);
    PointError   e;
    e.bias            = (point.value - reference.value) / scale;
    e.noise           = point.standard_error / scale;
    e.reference_noise = reference.standard_error / scale;
    e.total           = std::hypot(e.bias, e.noise);
    e.resolved = std::abs(e.bias) > 2 * std::hypot(e.noise, e.reference_noise);
    return e;
  }


  PointError
  reported_error(const MeasuredValue &point)
  {
    PointError e;
    e.bias     = point.value;
    e.total    = std::abs(point.value);
    e.resolved = true;
    return e;
  }


  std::vector<std::size_t>
  pareto_front(const std::vector<double> &cost,
               const std::vector<double> &error)
  {
    std::vector<std::size_t> order;
    for (std::size_t i = 0; i < cost.size(); ++i)
      if (std::isfinite(cost[i]) && std::isfinite(error[i]))
        order.push_back(i);
    // By cost, ties by error: a point is on the front when it errs less
    // than every cheaper (or equally cheap, listed earlier) point.
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return cost[a] != cost[b] ? cost[a] < cost[b] : error[a] < error[b];
    });
    std::vector<std::size_t> front;
    double                   best = INFINITY;
    for (const std::size_t i : order)
      if (error[i] < best)
        {
          front.push_back(i);
          best = error[i];
        }
    return front;
  }


  std::vector<PointError>
  AccuracyStudy::errors(std::size_t quantity) const
  {
    std::vector<PointError> e;
    for (const auto &p : points)
      e.push_back(reference == reported ?
                    reported_error(p.values[quantity]) :
                    error_against(p.values[quantity],
                                  points[reference].values[quantity]));
    return e;
  }


  namespace
  {
    std::vector<double>
    costs(const AccuracyStudy &study)
    {
      std::vector<double> c;
      for (const auto &p : study.points)
        c.push_back(p.cpu_seconds);
      return c;
    }

    /// The errors the front is made of: a flagged point's is unknown.
    std::vector<double>
    front_errors(const AccuracyStudy           &study,
                 const std::vector<PointError> &errors)
    {
      std::vector<double> t;
      for (std::size_t i = 0; i < errors.size(); ++i)
        t.push_back(study.points[i].flag.empty() ? errors[i].total : NAN);
      return t;
    }

    std::string
    quoted_csv(const std::string &s)
    {
      return "\"" + s + "\"";
    }
  } // namespace


  std::string
  accuracy_csv(const AccuracyStudy &study)
  {
    std::ostringstream out;
    out << std::setprecision(8) << "# " << study.title << "\n# errors "
        << (study.reference == AccuracyStudy::reported ?
              "as the runs report them (against their closed-form "
              "references)" :
              "relative to the reference point '" +
                study.points[study.reference].label +
                "'; total = sqrt(bias^2 + noise^2)")
        << "\nsetting,cpu_seconds,quantity,value,standard_error,bias,noise,"
           "reference_noise,total_error,resolved,on_front,flag\n";
    for (std::size_t q = 0; q < study.quantities.size(); ++q)
      {
        const auto errors = study.errors(q);
        const auto front =
          pareto_front(costs(study), front_errors(study, errors));
        for (std::size_t i = 0; i < study.points.size(); ++i)
          {
            const auto &p = study.points[i];
            const auto &e = errors[i];
            out << quoted_csv(p.label) << ',' << p.cpu_seconds << ','
                << study.quantities[q] << ',' << p.values[q].value << ','
                << p.values[q].standard_error << ',' << e.bias << ',' << e.noise
                << ',' << e.reference_noise << ',' << e.total << ','
                << (e.resolved ? "yes" : "no") << ','
                << (std::count(front.begin(), front.end(), i) ? "yes" : "no")
                << ',' << quoted_csv(p.flag) << '\n';
          }
      }
    return out.str();
  }


  std::vector<std::string>
  write_accuracy_plots(const std::filesystem::path &directory,
                       const std::string           &stem,
                       const AccuracyStudy         &study)
  {
    std::vector<std::string> problems;
    for (std::size_t q = 0; q < study.quantities.size(); ++q)
      {
        const auto errors = study.errors(q);
        const auto cost   = costs(study);
        const auto front  = pareto_front(cost, front_errors(study, errors));
        // An exact point (the reference itself, or a setting whose result
        // equals it) has no place on a log axis: it is drawn at a third of
        // the smallest nonzero error, labelled as exact.
        double smallest = INFINITY;
        for (const auto &e : errors)
          if (e.total > 0)
            smallest = std::min(smallest, e.total);
        const auto shown = [&](double total) {
          return total > 0               ? total :
                 std::isfinite(smallest) ? smallest / 3 :
                                           1e-16;
        };

        PlotCurve all;
        all.title  = "runs (labelled by setting)";
        all.line   = false;
        all.colour = "blue";
        PlotCurve flagged;
        flagged.title  = "flagged (shear band, not converged, ...)";
        flagged.line   = false;
        flagged.colour = "gray50";
        for (std::size_t i = 0; i < study.points.size(); ++i)
          {
            if (!study.points[i].flag.empty())
              {
                flagged.x.push_back(cost[i]);
                flagged.y.push_back(shown(errors[i].total));
                flagged.labels.push_back(study.points[i].label + " (" +
                                         study.points[i].flag + ")");
                continue;
              }
            all.x.push_back(cost[i]);
            all.y.push_back(shown(errors[i].total));
            all.labels.push_back(study.points[i].label +
                                 (errors[i].total == 0 ? " (error 0)" : ""));
          }
        PlotCurve best;
        best.title  = "Pareto front";
        best.colour = "red";
        for (const std::size_t i : front)
          {
            best.x.push_back(cost[i]);
            best.y.push_back(shown(errors[i].total));
          }

        CurvePlot plot;
        plot.title   = study.title + ": " + study.quantities[q];
        plot.x_label = "CPU s";
        plot.y_label = study.reference == AccuracyStudy::reported ?
                         "error against the closed form" :
                         "relative error, sqrt(bias^2 + noise^2)";
        plot.log_x   = true;
        plot.log_y   = true;
        plot.key     = "bottom left"; // nothing is cheap and accurate
        plot.curves  = {best, all};
        if (!flagged.x.empty())
          plot.curves.push_back(flagged);
        const std::string problem = write_curve_plot(
          directory / (stem + "_" + study.quantities[q] + ".png"), plot);
        if (!problem.empty())
          problems.push_back(problem);
      }
    return problems;
  }
} // namespace cohflow::coupling
