#include <coupling/json.h>
#include <coupling/output_directory.h>
#include <coupling/run_cost.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace cohflow::coupling
{
  void
  write_run_cost(const std::filesystem::path &file, const RunCost &cost)
  {
    std::ostringstream out;
    out << "{\n  \"format\": \"cohflow run cost\",\n  \"format_version\": 1,\n"
        << "  \"cpu_seconds\": " << json::number(cost.cpu_seconds) << ",\n"
        << "  \"wall_seconds\": " << json::number(cost.wall_seconds) << ",\n"
        << "  \"preparation_cpu_seconds\": "
        << json::number(cost.preparation_cpu_seconds) << ",\n"
        << "  \"calibration_cpu_seconds\": "
        << json::number(cost.calibration_cpu_seconds) << ",\n"
        << "  \"ranks\": " << cost.ranks << "\n}\n";
    write_text_atomically(file, out.str());
  }


  RunCost
  read_run_cost(const std::filesystem::path &file)
  {
    std::ifstream in(file);
    if (!in)
      throw std::runtime_error("cannot read the run cost " + file.string());
    std::ostringstream text;
    text << in.rdbuf();
    try
      {
        RunCost c;
        c.cpu_seconds  = json::find_number(text.str(), "cpu_seconds");
        c.wall_seconds = json::find_number(text.str(), "wall_seconds");
        c.preparation_cpu_seconds =
          json::find_number(text.str(), "preparation_cpu_seconds");
        // Since the pipeline studies; older files had no calibration.
        if (text.str().find("\"calibration_cpu_seconds\"") != std::string::npos)
          c.calibration_cpu_seconds =
            json::find_number(text.str(), "calibration_cpu_seconds");
        c.ranks = unsigned(json::find_number(text.str(), "ranks"));
        return c;
      }
    catch (const std::runtime_error &e)
      {
        throw std::runtime_error(file.string() + ": " + e.what());
      }
  }
} // namespace cohflow::coupling
