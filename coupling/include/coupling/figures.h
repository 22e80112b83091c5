#pragma once

// The paper's figures from a rheology table, rendered by gnuplot
// (pngcairo): for each figure a data file, a script and the PNG, written
// into one directory (the script and data stay, so a figure can be
// restyled by hand).
//
//   fig3a_q_over_p.png         q/p vs I per eta, with the mu(I) fit   (Fig. 3a)
//   fig3b_packing_fraction.png nu vs I per eta                        (Fig. 3b)
//   fig4_cohesion.png          c/(p eta) vs I per eta > 0             (Fig. 4)
//   fig5_texture.png           Z and a_c vs I per eta                 (Fig. 5)
//   fig6_collapse.png          c/(p eta), nu/nu_max, Z, a_c vs Ic     (Fig. 6)
//   fig7_q_over_p_vs_Ic.png    q/p vs Ic with the analytic estimates  (Fig. 7)
//
// Points sit at the measured I (and Ic from the measured I and eta); the
// error bars are the standard deviation over the steady records, as in the
// paper. Figures that need a fit that is missing are drawn without the
// fitted curve (and Fig. 6/7 with alpha = 0 when the collapse fit failed);
// a panel of a quantity the table has no finite value of (a closed-form
// table has no packing fraction, Z or a_c) says so instead of a plot.

#include <coupling/rheology_table.h>

#include <filesystem>
#include <string>
#include <vector>

namespace cohflow::coupling
{
  /// The PNG file names, in the order above.
  const std::vector<std::string> &
  figure_names();

  /// The plotted quantities (table field names) @p table has no finite
  /// value of: their panels are placeholders.
  std::vector<std::string>
  quantities_not_plotted(const RheologyTable &table);

  /// Writes every figure into @p directory. Returns an empty string, or
  /// what went wrong (gnuplot missing or failing, a failed write): figures are
  /// a by-product and never stop a run.
  std::string
  write_figures(const RheologyTable         &table,
                const std::filesystem::path &directory,
                const std::string           &gnuplot = "gnuplot");
} // namespace cohflow::coupling
