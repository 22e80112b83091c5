#include <coupling/figures.h>
#include <coupling/fits.h>
#include <coupling/gnuplot.h>
#include <coupling/output_directory.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

namespace cohflow::coupling
{
  namespace
  {
    constexpr const char *data_name = "figures.dat";

    std::string
    number(double x)
    {
      if (!std::isfinite(x))
        return "NaN";
      std::ostringstream out;
      out.precision(10);
      out << x;
      return out.str();
    }

    /// Fitted parameters by name: every finite one, also of fits flagged
    /// for undetermined parameters (their curve still describes the data).
    std::map<std::string, double>
    fitted(const RheologyTable &t)
    {
      std::map<std::string, double> p;
      for (const auto &f : t.fits())
        for (const auto &q : f.parameters)
          if (std::isfinite(q.value))
            p[q.name] = q.value;
      return p;
    }

    double
    get(const std::map<std::string, double> &p, const std::string &name)
    {
      const auto it = p.find(name);
      return it == p.end() ? NAN : it->second;
    }

    /// One block per eta (gnuplot `index j`), one row per I with values.
    std::string
    figure_data(const RheologyTable &t, const std::map<std::string, double> &p)
    {
      const double alpha = std::isfinite(get(p, "alpha")) ? get(p, "alpha") : 0;
      const double nu0 = get(p, "nu_max0"), eta0 = get(p, "eta0");
      std::ostringstream out;
      out << "# I_meas eta_target q/p std nu std c/(p eta) std Z std a_c std "
             "Ic nu/nu_max std eta_meas banded\n";
      for (std::size_t j = 0; j < t.adhesion_indices().size(); ++j)
        {
          const double eta_t = t.adhesion_indices()[j];
          bool         any   = false;
          for (std::size_t i = 0; i < t.inertial_numbers().size(); ++i)
            {
              const auto pt = t.point(i, j);
              if (pt.n_replicas_used == 0)
                continue;
              any              = true;
              const auto  &f   = pt.fields;
              const double im  = f.at("inertial_number").mean;
              const double eta = f.at("adhesion_index").mean;
              // eta0 is missing for a cohesionless table (eta = 0 rows).
              const double nmax =
                std::isfinite(eta0) ? nu0 / (1 + eta / eta0) : nu0;
              const auto &c  = f.at("c_over_p");
              const auto &nu = f.at("packing_fraction");
              out << number(im) << ' ' << number(eta_t);
              for (const char *q : {"q_over_p", "packing_fraction"})
                out << ' ' << number(f.at(q).mean) << ' '
                    << number(f.at(q).std);
              out << ' ' << number(eta > 0 ? c.mean / eta : NAN) << ' '
                  << number(eta > 0 ? c.std / eta : NAN);
              for (const char *q : {"coordination", "anisotropy"})
                out << ' ' << number(f.at(q).mean) << ' '
                    << number(f.at(q).std);
              out << ' ' << number(cohesive_inertial_number(im, eta, alpha))
                  << ' ' << number(nu.mean / nmax) << ' '
                  << number(nu.std / nmax) << ' ' << number(eta) << ' '
                  << (pt.status == CellStatus::shear_band) << ' '
                  << number(f.at("coordination_interval").mean) << ' '
                  << number(f.at("coordination_interval").std) << '\n';
            }
          if (!any) // keep the block numbering: one undefined row
            out << "NaN " << number(eta_t) << " NaN NaN NaN NaN NaN NaN NaN "
                << "NaN NaN NaN NaN NaN NaN NaN 0 NaN NaN\n";
          out << "\n\n";
        }
      return out.str();
    }

    std::string
    header(const RheologyTable &t, const std::map<std::string, double> &p)
    {
      std::ostringstream out;
      out << "# Written by cohflow (coupling/figures.cc); gnuplot -e "
             "\"outfile='x.png'\" this.gp\n"
          << "if (!exists('outfile')) outfile = 'figure.png'\n"
          << "set terminal pngcairo size 900,650 enhanced font 'Sans,12'\n"
          << "set output outfile\n"
          << "data = '" << data_name << "'\n"
          << "N = " << t.adhesion_indices().size() << "\n"
          << "etas = '";
      for (double e : t.adhesion_indices())
        out << number(e) << ' ';
      out << "'\neta(j) = real(word(etas, j))\n"
          << "set key left top\nset grid\nset bars small\n";
      for (const char *name :
           {"mu1", "mu2", "I0", "k0", "beta", "alpha", "nu_max0", "eta0"})
        out << name << " = " << number(get(p, name)) << "\n";
      // The q/p axis follows the means of the homogeneous cells: one noisy
      // cell's std over records (p near 0 in a small fast cell) or a banded
      // cell far above the flow curve must not flatten the figure; banded
      // cells above the axis are counted on it instead.
      double              qp_max = 0;
      std::vector<double> banded;
      for (std::size_t i = 0; i < t.inertial_numbers().size(); ++i)
        for (std::size_t j = 0; j < t.adhesion_indices().size(); ++j)
          {
            const auto   pt = t.point(i, j);
            const double q  = pt.fields.at("q_over_p").mean;
            if (!std::isfinite(q))
              continue;
            if (pt.status == CellStatus::shear_band)
              banded.push_back(q);
            else
              qp_max = std::max(qp_max, q);
          }
      if (qp_max == 0) // only banded cells: they set the axis
        for (const double q : banded)
          qp_max = std::max(qp_max, q);
      const double top   = qp_max > 0 ? 1.4 * qp_max : 1.0;
      const auto   above = std::count_if(banded.begin(),
                                       banded.end(),
                                       [&](double q) { return q > top; });
      out << "qpmax = " << number(top) << "\n"
          << "qp_note = '"
          << (above > 0 ?
                std::to_string(above) + " shear-band cell(s) above the axis" :
                std::string())
          << "'\n";
      out << "if (alpha != alpha) alpha = 0\n"
          << "mu(I) = mu1 + (mu2 - mu1)/(1 + I0/I)\n"
          << "cp(Ic, e) = k0*e/(1 - beta*log(1 - Ic))\n"
          << "# (P4) with I = Ic sqrt(1 + alpha eta): the analytic q/p(Ic)\n"
          << "qp(Ic, e) = mu(Ic*sqrt(1 + alpha*e)) + cp(Ic, e)*sqrt(1 - "
             "mu(Ic*sqrt(1 + alpha*e))**2)\n"
          << "label(j) = sprintf('{/Symbol h} = %g', eta(j))\n";
      return out.str();
    }

    /// Per-eta points with error bars: x column, y column, std column.
    /// Shear-banded cells (column 17; never fitted) as open circles.
    std::string
    points(int x, int y, int err, int first = 1)
    {
      std::ostringstream out;
      const auto         use = [&](const char *keep) {
        out << "for [j=" << first << ":N] data index (j-1) using " << x
            << ":($17 " << keep << " 0 ? $" << y << " : 1/0):" << err
            << " with yerrorbars ";
      };
      use("==");
      out << "pt 7 ps 1.2 lc j title label(j), ";
      use(">");
      out << "pt 6 ps 1.2 lc j notitle, "
          << "1/0 with points pt 6 ps 1.2 lc 'black' "
          << "title 'open: shear band (not fitted)'";
      return out.str();
    }

    /// A placeholder panel (gnuplot refuses to plot only undefined points).
    std::string
    unavailable(const std::string &why)
    {
      return "set label 1 '" + why +
             "' at graph 0.5,0.5 center\nplot [0.5:1] [0:1] -1 notitle\n"
             "unset label 1\n";
    }

    /// The quantities a figure plots, by table field name.
    const std::vector<std::string> &
    plotted_quantities()
    {
      static const std::vector<std::string> q = {"q_over_p",
                                                 "packing_fraction",
                                                 "c_over_p",
                                                 "coordination",
                                                 "coordination_interval",
                                                 "anisotropy"};
      return q;
    }

    /// Those of plotted_quantities() with a finite mean at some used point.
    std::set<std::string>
    finite_quantities(const RheologyTable &t)
    {
      std::set<std::string> finite;
      for (std::size_t i = 0; i < t.inertial_numbers().size(); ++i)
        for (std::size_t j = 0; j < t.adhesion_indices().size(); ++j)
          {
            const auto pt = t.point(i, j);
            if (pt.n_replicas_used == 0)
              continue;
            for (const auto &q : plotted_quantities())
              if (const auto f = pt.fields.find(q);
                  f != pt.fields.end() && std::isfinite(f->second.mean))
                finite.insert(q);
          }
      return finite;
    }

    /// A panel of @p quantity: "plot @p what" or, when the table has no
    /// finite value of it (a closed-form table has q/p and c/p only), a
    /// placeholder saying so.
    std::string
    panel(const std::set<std::string> &finite,
          const std::string           &quantity,
          const std::string           &what)
    {
      if (finite.count(quantity) == 0)
        return unavailable("no finite " + quantity + " in the table");
      return "plot " + what + "\n";
    }

    struct Figure
    {
      std::string name;
      std::string body;
    };

    /// @p first_cohesive: 1-based index of the first eta > 0 in the
    /// table's eta axis, 0 if it has none (a cohesionless campaign).
    /// @p finite: finite_quantities() of the table (all of them by
    /// default, for the names).
    std::vector<Figure>
    figures(const std::map<std::string, double> &p,
            int                                  first_cohesive,
            const std::set<std::string> &finite = {plotted_quantities().begin(),
                                                   plotted_quantities().end()})
    {
      const bool mu_ok  = std::isfinite(get(p, "mu1"));
      const bool coh_ok = std::isfinite(get(p, "k0"));
      const bool nu_ok  = std::isfinite(get(p, "nu_max0"));
      // c/p of the cohesive rows against column x (I or Ic), then @p curves.
      const auto cohesion_panel = [&](int x, const std::string &curves) {
        if (first_cohesive == 0)
          return unavailable("no c/p: the table has no cohesive cells");
        if (!mu_ok)
          return unavailable("no c/p: the mu(I) fit failed");
        return panel(finite,
                     "c_over_p",
                     points(x, 7, 8, first_cohesive) + curves);
      };
      std::vector<Figure> f;
      f.push_back(
        {"fig3a_q_over_p",
         // The key at the bottom: q/p < mu1 stays empty.
         "set logscale x\nset xlabel 'I'\nset ylabel 'q/p'\nset yrange [0:qpmax]\n"
         "set label 2 qp_note at graph 0.98, 0.96 right\n"
         "set key right bottom\n"
         "set title 'q/p vs I (error bars: std over records)'\n" +
           panel(finite,
                 "q_over_p",
                 points(1, 3, 4) +
                   (mu_ok ? ", mu(x) with lines lw 2 lc 'black' title "
                            "sprintf('{/Symbol m}(I): {/Symbol m}_1 = %.3f, "
                            "{/Symbol m}_2 = %.3f, I_0 = %.3f', mu1, mu2, I0)" :
                            ""))});
      f.push_back({"fig3b_packing_fraction",
                   "set logscale x\nset xlabel 'I'\nset ylabel '{/Symbol n}'\n"
                   "set key left bottom\n"
                   "set title 'packing fraction vs I'\n" +
                     panel(finite, "packing_fraction", points(1, 5, 6))});
      f.push_back({"fig4_cohesion",
                   "set logscale x\nset xlabel 'I'\nset ylabel 'c/(p "
                   "{/Symbol h})'\nset key right top\n"
                   "set title 'cohesion (P4, consistent form) vs I'\n" +
                     cohesion_panel(1, "")});
      // Z over the record interval does not depend on the time step; the
      // snapshot's does (docs/shear.md), kept beside it.
      f.push_back({"fig5_texture",
                   "set terminal pngcairo size 1500,520 enhanced font "
                   "'Sans,11'\nset output outfile\n"
                   "set multiplot layout 1,3\nset logscale x\nset xlabel "
                   "'I'\nset key right top\nset ylabel 'Z'\nset title "
                   "'coordination number over the record interval'\n" +
                     panel(finite, "coordination_interval", points(1, 18, 19)) +
                     "set title 'coordination number of the snapshot "
                     "(depends on the step)'\n" +
                     panel(finite, "coordination", points(1, 9, 10)) +
                     "set ylabel 'a_c'\nset key left top\nset title "
                     "'contact anisotropy'\n" +
                     panel(finite, "anisotropy", points(1, 11, 12)) +
                     "unset multiplot\n"});
      f.push_back(
        {"fig6_collapse",
         "set terminal pngcairo size 1100,850 enhanced font 'Sans,11'\n"
         "set output outfile\nset multiplot layout 2,2 title "
         "sprintf('collapse vs I_c = I/sqrt(1 + {/Symbol a h}), {/Symbol "
         "a} = %.3f', alpha)\nset logscale x\nset xlabel 'I_c'\n"
         "set key right top\nset ylabel 'c/(p {/Symbol h})'\n" +
           cohesion_panel(13,
                          coh_ok ?
                            ", cp(x, 1) with lines dt 2 lw 2 lc 'black' title "
                            "sprintf('eq. 8: k_0 = %.3f, {/Symbol b} = %.2f', "
                            "k0, beta)" :
                            "") +
           "set key left bottom\nset ylabel '{/Symbol n}/{/Symbol "
           "n}_{max}({/Symbol h})'\n" +
           (nu_ok ?
              panel(finite, "packing_fraction", points(13, 14, 15)) :
              unavailable("no nu_{max}: the packing-fraction fit failed")) +
           "set key right top\nset ylabel 'Z'\n" +
           panel(finite, "coordination", points(13, 9, 10)) +
           "set key left top\nset ylabel 'a_c'\n" +
           panel(finite, "anisotropy", points(13, 11, 12)) +
           "unset multiplot\n"});
      f.push_back(
        {"fig7_q_over_p_vs_Ic",
         "set logscale x\nset xlabel 'I_c'\nset ylabel 'q/p'\nset yrange [0:qpmax]\n"
         "set label 2 qp_note at graph 0.98, 0.96 right\n"
         "set title 'q/p vs I_c with the analytic estimates "
         "(P4, P6, P8)'\nset samples 300\n" +
           panel(finite,
                 "q_over_p",
                 points(13, 3, 4) + (mu_ok && coh_ok ?
                                       ", for [j=1:N] qp(x, eta(j)) with "
                                       "lines lw 1.5 lc j notitle" :
                                       ""))});
      return f;
    }

    /// Writes @p name.gp and renders @p name.png from it.
    void
    render(const std::filesystem::path &dir,
           const std::string           &name,
           const std::string           &script,
           const std::string           &gnuplot)
    {
      const auto gp = dir / (name + ".gp");
      write_text_atomically(gp, script);
      render_png(dir / (name + ".png"), gp, gnuplot);
    }
  } // namespace

  const std::vector<std::string> &
  figure_names()
  {
    static const std::vector<std::string> names = [] {
      std::vector<std::string> n;
      for (const auto &f : figures({}, 0))
        n.push_back(f.name + ".png");
      return n;
    }();
    return names;
  }

  std::vector<std::string>
  quantities_not_plotted(const RheologyTable &table)
  {
    const auto               finite = finite_quantities(table);
    std::vector<std::string> missing;
    for (const auto &q : plotted_quantities())
      if (finite.count(q) == 0)
        missing.push_back(q);
    return missing;
  }

  std::string
  write_figures(const RheologyTable         &table,
                const std::filesystem::path &directory,
                const std::string           &gnuplot)
  {
    try
      {
        std::filesystem::create_directories(directory);
        const auto p = fitted(table);
        write_text_atomically(directory / data_name, figure_data(table, p));
        const std::string head = header(table, p);
        std::string       problems;
        const auto       &etas = table.adhesion_indices();
        const auto first = std::find_if(etas.begin(), etas.end(), [](double e) {
          return e > 0;
        });
        const int  first_cohesive =
          first == etas.end() ? 0 : int(first - etas.begin()) + 1;
        for (const auto &f :
             figures(p, first_cohesive, finite_quantities(table)))
          try
            {
              render(directory, f.name, head + f.body, gnuplot);
            }
          catch (const std::exception &e) // the others may still work
            {
              problems +=
                (problems.empty() ? "" : "; ") + std::string(e.what());
            }
        return problems;
      }
    catch (const std::exception &e)
      {
        return e.what();
      }
  }
} // namespace cohflow::coupling
