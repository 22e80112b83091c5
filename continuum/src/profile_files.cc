#include "profile_files.h"

#include <coupling/gnuplot.h>
#include <coupling/output_directory.h>

#include <algorithm>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace cohflow::continuum
{
  // profile.csv, profile.png (gnuplot, pngcairo), summary.json/.txt,
  // coverage.json (a law that tracks its queries).
  void
  write_profile_files(const std::filesystem::path &dir,
                      const FlowSummary           &summary,
                      const ProfileAxis           &axis)
  {
    std::ostringstream csv;
    csv << std::setprecision(12) << axis.name
        << ",u,u_reference,p,I,eta_eff,shear_rate,stress,yield_stress\n";
    for (const auto &pt : summary.profile)
      csv << pt.s << ',' << pt.u << ',' << pt.u_reference << ',' << pt.pressure
          << ',' << pt.I << ',' << pt.viscosity << ',' << pt.shear_rate << ','
          << pt.stress << ',' << pt.yield_stress << '\n';
    coupling::write_text_atomically(dir / "profile.csv", csv.str());
    // The same table whitespace-separated (numdiff, awk, gnuplot).
    std::string dat = "# " + csv.str();
    std::replace(dat.begin(), dat.end(), ',', ' ');
    coupling::write_text_atomically(dir / "profile.dat", dat);
    coupling::write_text_atomically(dir / "summary.json", summary.to_json());
    coupling::write_text_atomically(dir / "summary.txt", summary.to_text());
    if (summary.coverage.tracked)
      coupling::write_text_atomically(dir / "coverage.json",
                                      summary.coverage.to_json());

    std::ostringstream gp;
    gp << "set terminal pngcairo size 900,650 font 'sans,12'\n"
       << "if (!exists('outfile')) outfile = 'profile.png'\n"
       << "set output outfile\n"
       << "set datafile separator ','\n"
       << "set grid\n"
       << (axis.vertical ? "set key left top\n" : "set key center center\n")
       << "set title '" << summary.scene << ", " << summary.rheology
       << "' noenhanced\n"; // file names carry underscores
    const std::string fe_cols  = axis.vertical ? "2:1" : "1:2";
    const std::string ref_cols = axis.vertical ? "3:1" : "1:3";
    const std::string s_label  = "'" + axis.name + " [m]'";
    gp << (axis.vertical ?
             "set xlabel 'u [m/s]'\nset ylabel " + s_label + "\n" :
             "set xlabel " + s_label + "\nset ylabel 'u [m/s]'\n")
       << "plot 'profile.csv' skip 1 using " << fe_cols
       << " with lines lw 3 lc rgb '#1f77b4' title 'finite elements'";
    if (!summary.reference.empty())
      gp << ", '' skip 1 using " << ref_cols
         << " with lines lw 2 dt 2 lc rgb '#d62728' title 'reference: "
         << summary.reference << "'";
    gp << "\n";
    coupling::write_text_atomically(dir / "profile.gp", gp.str());
    // A picture gnuplot could not draw is a warning (the numbers are in
    // profile.csv); one the disk could not take is the write error it is.
    try
      {
        coupling::render_png(dir / "profile.png", dir / "profile.gp");
      }
    catch (const coupling::WriteError &)
      {
        throw;
      }
    catch (const std::exception &e)
      {
        std::cerr << "cohflow: warning: no profile.png: " << e.what()
                  << std::endl;
      }
  }
} // namespace cohflow::continuum
