// Pictures through gnuplot (coupling/gnuplot.h, figures.h): a picture is
// complete or absent, and a table without some quantity is plotted with
// what it has.

#include <coupling/figures.h>
#include <coupling/gnuplot.h>
#include <coupling/output_directory.h>
#include <coupling/rheology_tabulated.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "../scratch.h"

namespace fs = std::filesystem;
using namespace cohflow::coupling;

namespace
{
  /// An executable script standing in for gnuplot: it writes @p bytes of a
  /// PNG's start into the file named by `outfile` and exits 0, as gnuplot
  /// does when its terminal cannot write (a full disk).
  fs::path
  short_writing_gnuplot(const fs::path &dir, int bytes)
  {
    const fs::path fake = dir / "fake_gnuplot";
    std::ofstream(fake)
      << "#!/bin/sh\n"
         "# -e \"outfile='NAME'\" SCRIPT\n"
         "name=$(printf '%s' \"$2\" | sed \"s/^outfile='\\(.*\\)'$/\\1/\")\n"
         "printf '\\211PNG\\r\\n\\032\\n' > \"$name\"\n"
         "head -c "
      << bytes << " /dev/zero >> \"$name\"\n";
    fs::permissions(fake, fs::perms::owner_all);
    return fake;
  }

  std::string
  message_of(const std::function<void()> &f)
  {
    try
      {
        f();
      }
    catch (const std::exception &e)
      {
        return e.what();
      }
    return "no error";
  }
} // namespace

TEST(Gnuplot, APictureThatStopsShortIsAWriteErrorAndLeavesNoFile)
{
  const fs::path dir = cohflow::testing::scratch_directory("plot_short");
  const fs::path gp  = dir / "x.gp";
  write_text_atomically(gp, "plot x\n");
  const fs::path png = dir / "x.png";
  EXPECT_THROW(render_png(png, gp, short_writing_gnuplot(dir, 100).string()),
               WriteError);
  const auto why = message_of(
    [&] { render_png(png, gp, short_writing_gnuplot(dir, 100).string()); });
  EXPECT_NE(why.find("stops short"), std::string::npos) << why;
  EXPECT_FALSE(fs::exists(png));
  for (const auto &entry : fs::directory_iterator(dir)) // no temporary left
    EXPECT_EQ(entry.path().filename().string().find(".x.png.tmp"),
              std::string::npos);
}

TEST(Gnuplot, AMissingGnuplotIsCalledMissing)
{
  const fs::path dir = cohflow::testing::scratch_directory("plot_missing");
  write_text_atomically(dir / "x.gp", "plot x\n");
  const auto why = message_of([&] {
    render_png(dir / "x.png", dir / "x.gp", "cohflow-no-such-gnuplot");
  });
  EXPECT_NE(why.find("is not installed"), std::string::npos) << why;
}

TEST(Gnuplot, AFailingScriptIsReportedWithGnuplotsComplaint)
{
  const fs::path dir = cohflow::testing::scratch_directory("plot_fails");
  write_text_atomically(dir / "x.gp",
                        "set terminal pngcairo\nset output outfile\n"
                        "plot '-' using 1:2\nNaN NaN\ne\n");
  const auto why = message_of([&] { render_png(dir / "x.png", dir / "x.gp"); });
  EXPECT_EQ(why.find("not installed"), std::string::npos) << why;
  EXPECT_NE(why.find("x.gp\" line 5: "), std::string::npos) << why;
  EXPECT_FALSE(fs::exists(dir / "x.png"));
}

TEST(Figures, ATableWithoutSomeQuantitiesIsPlottedWithWhatItHas)
{
  // The closed-form table has q/p and c/p only (packing fraction, both
  // Z and a_c NaN): gnuplot refused those panels ("all points y value
  // undefined") and the error blamed gnuplot.
  const auto t = closed_form_table({},
                                   spaced(1e-3, 0.5, 5, true),
                                   spaced(0, 20, 3, false),
                                   0.01);
  EXPECT_EQ(quantities_not_plotted(t),
            (std::vector<std::string>{"packing_fraction",
                                      "coordination",
                                      "coordination_interval",
                                      "anisotropy"}));
  const fs::path dir = cohflow::testing::scratch_directory("figures_nan");
  ASSERT_EQ(write_figures(t, dir), "");
  for (const auto &name : figure_names())
    EXPECT_TRUE(fs::exists(dir / name)) << name;
  std::ifstream     gp(dir / "fig3b_packing_fraction.gp");
  const std::string text((std::istreambuf_iterator<char>(gp)), {});
  EXPECT_NE(text.find("no finite packing_fraction in the table"),
            std::string::npos);
}
