// Every study scene (data/scenes/studies/, generated from studies.txt by
// scripts/studies, and its base files) parses and passes its verb's checks:
// a campaign file (subsection Campaign) with `calibrate`, the others with
// `shear`. With COHFLOW_PARSED_STUDIES set to a directory, the complete
// parameter set each file parses to is written there (NAME.prm, ShortPRM),
// so that two versions of the files can be compared value by value.

#include <deal.II/base/parameter_handler.h>

#include <gtest/gtest.h>
#include <parameter_file.h>
#include <verb.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using namespace cohflow::apps;

namespace
{
  std::vector<fs::path>
  study_files()
  {
    std::vector<fs::path> files;
    const fs::path dir = fs::path(COHFLOW_SOURCE_DIR) / "data/scenes/studies";
    for (const auto &e : fs::recursive_directory_iterator(dir))
      if (e.path().extension() == ".prm")
        files.push_back(e.path());
    std::sort(files.begin(), files.end());
    return files;
  }

  bool
  is_campaign(const fs::path &file)
  {
    std::ifstream in(file);
    for (std::string line; std::getline(in, line);)
      if (line.rfind("subsection Campaign", 0) == 0)
        return true;
    return false;
  }
} // namespace

TEST(StudyScenes, EveryStudyFileParses)
{
  const auto files = study_files();
  // 46 generated scenes, the campaign file and the three bases.
  EXPECT_GE(files.size(), 50u);
  const char *out = std::getenv("COHFLOW_PARSED_STUDIES");
  for (const auto &file : files)
    {
      SCOPED_TRACE(file.string());
      auto       verbs = make_verbs();
      const auto name  = is_campaign(file) ? "calibrate" : "shear";
      const auto verb =
        std::find_if(verbs.begin(), verbs.end(), [&](const auto &v) {
          return v->name() == name;
        });
      ASSERT_NE(verb, verbs.end());
      dealii::ParameterHandler prm;
      (*verb)->declare_parameters(prm);
      try
        {
          parse_parameter_file(prm, file);
          (*verb)->parse_parameters(prm);
        }
      catch (const ParameterFileError &e)
        {
          ADD_FAILURE() << e.what();
          continue;
        }
      catch (const ParameterError &e)
        {
          ADD_FAILURE() << locate(e, file).what();
          continue;
        }
      if (out != nullptr)
        {
          std::ofstream text(fs::path(out) / file.filename());
          prm.print_parameters(text, dealii::ParameterHandler::ShortPRM);
        }
    }
}
