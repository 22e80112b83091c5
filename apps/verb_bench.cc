// `cohflow bench study.prm`: what accuracy costs in time (docs/accuracy.md).
// An accuracy study runs one scene (a `shear` or `flow` file) at every
// setting of its factors, each as that verb's own run in points/<setting>/
// (so each is resumable, and a finished one is reused when the study is
// run again), and writes the error of each quantity against CPU time with
// its Pareto front (study.csv, one PNG per quantity). A kernels study runs
// the Google Benchmark programs with the machine's description.

#include <deal.II/base/mpi.h>

#include <coupling/accuracy_study.h>
#include <coupling/json.h>
#include <coupling/output_directory.h>
#include <coupling/run_cost.h>

#include <unistd.h>

#include <array>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "bench_parameters.h"
#include "driver.h"
#include "info.h"
#include "interrupt.h"
#include "parameter_file.h"
#include "verb.h"

namespace cohflow::apps
{
  namespace
  {
    std::unique_ptr<Verb>
    verb_named(const std::string &name)
    {
      for (auto &v : make_verbs())
        if (v->name() == name)
          return std::move(v);
      throw std::logic_error("no verb " + name);
    }

    /// A quantity of a run's summary.json: a shear run's steady-state
    /// "name": {"mean": ..., "standard_error": ...}, or a flat number
    /// (a flow's) without an error.
    coupling::MeasuredValue
    summary_value(const std::string &summary, const std::string &name)
    {
      const auto nested = summary.find("\"" + name + "\": {\"mean\"");
      if (nested == std::string::npos)
        return {coupling::json::find_number(summary, name), 0};
      const std::string rest = summary.substr(nested);
      return {coupling::json::find_number(rest, "mean"),
              coupling::json::find_number(rest, "standard_error")};
    }

    /// Why a run's summary is not to be trusted, "" if it is: a flow that
    /// did not converge, a shear cell that banded or reached no steady
    /// state.
    std::string
    untrusted(const std::string &summary)
    {
      std::vector<std::string> why;
      for (const auto &[key, value, reason] :
           std::vector<std::array<std::string, 3>>{
             {"converged", "false", "not converged"},
             {"shear_band", "true", "shear band"},
             {"steady_state_reached", "false", "no steady state"}})
        if (summary.find("\"" + key + "\": " + value) != std::string::npos)
          why.push_back(reason);
      std::string flag;
      for (const auto &w : why)
        flag += (flag.empty() ? "" : ", ") + w;
      return flag;
    }

    /// A setting of the study, with the scene's parameter text at it.
    struct StudyPoint
    {
      StudySetting setting;
      std::string  text;
    };

    class BenchVerb : public Verb
    {
    public:
      std::string
      name() const override
      {
        return "bench";
      }

      std::string
      summary() const override
      {
        return "what accuracy costs in time: error against CPU time of a "
               "scene over its settings, or the kernel benchmarks";
      }

      bool
      can_resume() const override
      {
        return true;
      }

      bool
      has_finished(const coupling::OutputDirectory &output) const override
      {
        return std::filesystem::exists(output.file(
          parameters.study.kind == "kernels" ? "kernels.txt" : "study.csv"));
      }

      std::vector<std::string>
      owned_files() const override
      {
        return {"points/",
                "study.csv",
                "study.txt",
                "study_*",
                "kernels.txt",
                "kernels_*.json",
                "machine.txt"};
      }

      bool
      serial() const override
      {
        return true;
      }

      bool
      stops_on_signal() const override
      {
        return true;
      }

      void
      declare_parameters(dealii::ParameterHandler &prm) const override
      {
        BenchParameters::declare_parameters(prm);
      }

      /// Builds every point's scene file and checks it with the scene's
      /// verb, so that a bad factor or value is refused before any run.
      void
      parse_parameters(dealii::ParameterHandler &prm) override
      {
        parameters.parse_parameters(prm);
        points.clear();
        if (parameters.study.kind != "accuracy")
          return;
        scene_verb = verb_named(parameters.study.verb);
        for (const auto &setting : study_settings(parameters))
          points.push_back({setting, scene_text(setting)});
      }

      int
      run(const RunContext &context) override
      {
        if (parameters.study.kind == "kernels")
          return run_kernels(context);
        return run_accuracy(context);
      }

    private:
      BenchParameters         parameters;
      std::unique_ptr<Verb>   scene_verb;
      std::vector<StudyPoint> points;

      /// The base scene with the setting's values, checked by the verb.
      std::string
      scene_text(const StudySetting &setting) const
      {
        dealii::ParameterHandler prm;
        scene_verb->declare_parameters(prm);
        try
          {
            parse_parameter_file(prm, parameters.study.scene);
          }
        catch (const ParameterFileError &e)
          {
            throw ParameterError({"Study"}, "Scene", e.what());
          }
        for (std::size_t f = 0; f < parameters.factors.size(); ++f)
          set_value(prm, f, setting.value_of_factor[f]);
        try
          {
            scene_verb->parse_parameters(prm);
          }
        catch (const ParameterError &e)
          {
            throw ParameterError({"Study"},
                                 "Scene",
                                 "at the setting '" + setting.label + "', " +
                                   join(e.subsection) + "/" + e.entry + ": " +
                                   e.what());
          }
        return parameters_text(prm);
      }

      void
      set_value(dealii::ParameterHandler &prm,
                std::size_t               f,
                std::size_t               v) const
      {
        const auto       &factor = parameters.factors[f];
        const std::string name   = join(factor.subsection) + "/" + factor.entry;
        const std::vector<std::string> section{"Factor " +
                                               std::to_string(f + 1)};
        for (const auto &s : factor.subsection)
          prm.enter_subsection(s);
        std::string problem, entry = "Values";
        try
          {
            prm.set(factor.entry, factor.values[v]);
          }
        catch (const dealii::ParameterHandler::ExcEntryUndeclared &)
          {
            problem = "the " + parameters.study.verb + " scene has no entry " +
                      name + " (see cohflow " + parameters.study.verb +
                      " --print-parameters)";
            entry = "Parameter";
          }
        catch (const dealii::ExceptionBase &)
          {
            problem = "'" + factor.values[v] + "' is not a value of " + name +
                      " (see cohflow " + parameters.study.verb +
                      " --print-parameters)";
          }
        for (std::size_t k = 0; k < factor.subsection.size(); ++k)
          prm.leave_subsection();
        if (!problem.empty())
          throw ParameterError(section, entry, problem);
      }

      /// A finished point whose parameters are the setting's.
      bool
      finished(const StudyPoint &point, const std::filesystem::path &dir) const
      {
        if (!std::filesystem::exists(dir / "summary.json") ||
            !std::filesystem::exists(dir / "cost.json"))
          return false;
        return same_parameters(point, dir);
      }

      bool
      same_parameters(const StudyPoint            &point,
                      const std::filesystem::path &dir) const
      {
        const auto used = dir / "parameters.prm";
        return std::filesystem::exists(used) &&
               coupling::read_text(used) == point.text;
      }

      /// Runs (or resumes) the point's scene; the verb's exit code.
      int
      run_point(const StudyPoint            &point,
                const std::filesystem::path &dir,
                bool                         quiet)
      {
        const auto file =
          dir.parent_path() / (dir.filename().string() + ".prm");
        coupling::write_text_atomically(file, point.text);
        DriverOptions options;
        options.parameter_file = file;
        options.output         = dir;
        // Long (resumable) runs show their own progress and ETA; a short
        // one's report would bury the study's.
        options.quiet = quiet || !scene_verb->can_resume();
        // A run interrupted with a checkpoint continues; anything else in
        // the point's directory (a failed or stale run) is the study's to
        // replace.
        options.resume = scene_verb->can_resume() &&
                         std::filesystem::exists(dir / "checkpoint.bin") &&
                         same_parameters(point, dir);
        options.force  = !options.resume;
        const int code = drive(*scene_verb, options);
        stop_cleanly_on_signal(true); // the nested run reset it
        return code;
      }

      int
      run_accuracy(const RunContext &context)
      {
        const auto root = context.output.path() / "points";
        std::filesystem::create_directories(root);
        coupling::AccuracyStudy study;
        study.title      = parameters.study.title;
        study.quantities = parameters.study.quantities;
        study.reference = parameters.study.reported_errors ? study.reported : 0;
        std::vector<std::string> failed;
        double                   cpu_run = 0;
        std::size_t              n_run   = 0;
        for (std::size_t i = 0; i < points.size(); ++i)
          {
            const auto &point = points[i];
            const auto  dir   = root / point.setting.directory_name;
            const bool  reuse = finished(point, dir);
            if (!context.quiet)
              std::cout << "bench: " << i + 1 << "/" << points.size() << " "
                        << point.setting.label
                        << (reuse ? " (finished, reused)" : "")
                        << eta(cpu_run, n_run, points.size() - i) << std::endl;
            if (!reuse)
              {
                const int code = run_point(point, dir, context.quiet);
                if (stop_requested())
                  {
                    std::cerr << "cohflow bench: stopped; continue with "
                              << resume_command("bench",
                                                context.parameter_file,
                                                context.output.path())
                              << std::endl;
                    return interrupted_exit_code();
                  }
                if (code == 2)
                  throw std::runtime_error("the setting '" +
                                           point.setting.label +
                                           "' was refused (above)");
                if (code != 0)
                  failed.push_back(point.setting.label);
              }
            study.points.push_back(measure(point, dir));
            if (!reuse)
              {
                cpu_run += study.points.back().cpu_seconds;
                ++n_run;
              }
          }
        write_results(context, study, failed);
        return 0;
      }

      static std::string
      eta(double cpu_run, std::size_t n_run, std::size_t remaining)
      {
        if (n_run == 0)
          return "";
        std::ostringstream out;
        out << std::setprecision(2) << " (ETA ~"
            << cpu_run / n_run * remaining / 60 << " CPU min at the mean "
            << "so far)";
        return out.str();
      }

      coupling::AccuracyPoint
      measure(const StudyPoint &point, const std::filesystem::path &dir) const
      {
        coupling::AccuracyPoint p;
        p.label                 = point.setting.label;
        const auto summary_file = dir / "summary.json";
        if (!std::filesystem::exists(summary_file) ||
            !std::filesystem::exists(dir / "cost.json"))
          {
            p.cpu_seconds = NAN;
            p.values.assign(parameters.study.quantities.size(),
                            {double(NAN), 0.0});
            return p;
          }
        const auto cost = coupling::read_run_cost(dir / "cost.json");
        p.cpu_seconds   = cost.cpu_seconds;
        if (parameters.study.with_calibration_cost)
          p.cpu_seconds += cost.calibration_cpu_seconds;
        const std::string summary = coupling::read_text(summary_file);
        p.flag                    = untrusted(summary);
        for (const auto &q : parameters.study.quantities)
          try
            {
              p.values.push_back(summary_value(summary, q));
            }
          catch (const std::runtime_error &e)
            {
              throw std::runtime_error(summary_file.string() + ": " + e.what() +
                                       " (Study/Quantities)");
            }
        return p;
      }

      void
      write_results(const RunContext               &context,
                    const coupling::AccuracyStudy  &study,
                    const std::vector<std::string> &failed) const
      {
        const auto &out = context.output;
        const auto  problems =
          coupling::write_accuracy_plots(out.path(), "study", study);
        std::ostringstream text;
        text << "cohflow bench: " << study.title << "\n"
             << points.size() << " settings of "
             << parameters.study.scene.string() << " ("
             << parameters.study.design << ")\n";
        for (const auto &f : failed)
          text << "failed (its run's summary says why): " << f << "\n";
        for (const auto &p : problems)
          text << "no figure: " << p << "\n";
        text << table(study);
        coupling::write_text_atomically(out.file("study.txt"), text.str());
        coupling::write_text_atomically(out.file("study.csv"),
                                        coupling::accuracy_csv(study));
        if (!context.quiet)
          std::cout << text.str() << "results in " << out.path().string()
                    << ": study.csv, study.txt, study_<quantity>.png"
                    << std::endl;
        for (const auto &p : problems)
          std::cerr << "cohflow bench: warning: no figure: " << p << std::endl;
      }

      static std::string
      table(const coupling::AccuracyStudy &study)
      {
        std::ostringstream out;
        out << std::setprecision(3);
        for (std::size_t q = 0; q < study.quantities.size(); ++q)
          {
            const auto errors = study.errors(q);
            out << study.quantities[q] << ": setting, CPU s, value +- se, "
                << "total error (bias, noise)\n";
            for (std::size_t i = 0; i < study.points.size(); ++i)
              {
                const auto &p = study.points[i];
                out << "  " << std::left << std::setw(28) << p.label
                    << std::right << std::setw(10) << p.cpu_seconds << "  "
                    << std::setw(10) << p.values[q].value << " +- "
                    << std::setw(9) << p.values[q].standard_error << "  "
                    << std::setw(9) << errors[i].total << " (" << errors[i].bias
                    << ", " << errors[i].noise << ")"
                    << (errors[i].resolved ? "" : " [bias within noise]")
                    << (p.flag.empty() ? "" : " [" + p.flag + "]") << "\n";
              }
          }
        return out.str();
      }

      int
      run_kernels(const RunContext &context);
    };


    /// The build's bench/ directory, beside apps/ (build/apps/cohflow).
    std::filesystem::path
    bench_directory()
    {
      return std::filesystem::read_symlink("/proc/self/exe")
               .parent_path()
               .parent_path() /
             "bench";
    }

    std::string
    first_line_with(const std::filesystem::path &file, const std::string &key)
    {
      std::ifstream in(file);
      for (std::string line; std::getline(in, line);)
        if (line.rfind(key, 0) == 0)
          return line.substr(line.find(':') + 1);
      return " unknown";
    }

    std::string
    machine_description()
    {
      std::ostringstream out;
      out << "CPU       " << first_line_with("/proc/cpuinfo", "model name")
          << "\ncores     " << sysconf(_SC_NPROCESSORS_ONLN) << "\nload      "
          << coupling::read_text("/proc/loadavg") << "build     "
          << COHFLOW_BUILD_FLAGS << "\n";
      print_info(out);
      return out.str();
    }


    int
    BenchVerb::run_kernels(const RunContext &context)
    {
      const auto &k   = parameters.kernels;
      const auto &out = context.output;
      coupling::write_text_atomically(out.file("machine.txt"),
                                      machine_description());
      std::string report = machine_description();
      for (const auto &program : k.programs)
        {
          const auto binary = bench_directory() / program;
          if (!std::filesystem::exists(binary))
            throw std::runtime_error(
              "no benchmark program " + binary.string() +
              " (the build makes them when Google Benchmark, Debian "
              "libbenchmark-dev, is installed)");
          const auto json    = out.file("kernels_" + program + ".json");
          const auto console = out.file("kernels_" + program + ".txt.tmp");
          std::ostringstream command;
          command << "'" << binary.string() << "' --benchmark_filter='"
                  << k.filter << "' --benchmark_repetitions=" << k.repetitions
                  << " --benchmark_report_aggregates_only=true"
                  << " --benchmark_min_time=" << k.min_time
                  << " --benchmark_out_format=json --benchmark_out='"
                  << json.string() << "' > '" << console.string() << "' 2>&1";
          if (!context.quiet)
            std::cout << "bench: " << program << std::endl;
          const int         status = std::system(command.str().c_str());
          const std::string output = coupling::read_text(console);
          std::filesystem::remove(console);
          if (status != 0)
            throw std::runtime_error(program + " failed: " + output);
          report += "\n" + program + "\n" + output;
          if (!context.quiet)
            std::cout << output;
        }
      coupling::write_text_atomically(out.file("kernels.txt"), report);
      return 0;
    }
  } // namespace

  std::unique_ptr<Verb>
  make_bench_verb()
  {
    return std::make_unique<BenchVerb>();
  }
} // namespace cohflow::apps
