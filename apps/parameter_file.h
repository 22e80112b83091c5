#pragma once

// Reading a verb's parameter file with errors that name the file, the line,
// the parameter and what is allowed, before any work starts.

#include <deal.II/base/parameter_handler.h>

#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace cohflow::apps
{
  /// Patterns::Double(min) admits min itself: strictly positive values use
  /// a tiny minimum instead.
  inline const dealii::Patterns::Double positive(1e-300);

  /// A value that passed its Pattern but is inconsistent with the physics or
  /// with another value (e.g. dmax < dmin). Thrown by parse_parameters().
  class ParameterError : public std::runtime_error
  {
  public:
    ParameterError(std::vector<std::string> subsection,
                   std::string              entry,
                   const std::string       &message)
      : std::runtime_error(message)
      , subsection(std::move(subsection))
      , entry(std::move(entry))
    {}

    std::vector<std::string> subsection;
    std::string              entry;
  };

  /// A parameter file could not be used; what() is the complete message.
  class ParameterFileError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// Line (1-based) at which @p entry of @p subsection is set in a .prm
  /// file, or 0 if it is not set there (default value) or the file is not
  /// in .prm syntax.
  unsigned int
  line_of_entry(const std::filesystem::path    &file,
                const std::vector<std::string> &subsection,
                const std::string              &entry);

  /// The subsection path in effect at @p line of a .prm file (for a
  /// `subsection X` line, its parent).
  std::vector<std::string>
  subsection_at_line(const std::filesystem::path &file, unsigned int line);

  /// Parses @p file (.prm or .json) into @p prm. Throws ParameterFileError
  /// with a one-paragraph message for a missing file, an unknown entry or
  /// subsection, a value outside its Pattern, and (.prm) an entry set twice
  /// or a file that sets nothing (which would run every default of
  /// @p verb, named in the message).
  void
  parse_parameter_file(dealii::ParameterHandler    &prm,
                       const std::filesystem::path &file,
                       const std::string           &verb = "<verb>");

  /// Turns a ParameterError into the ParameterFileError a user sees.
  ParameterFileError
  locate(const ParameterError &error, const std::filesystem::path &file);

  /// Prints the declared parameters as a valid .prm file in declaration
  /// order, each entry with its documentation and what values it allows.
  void
  print_documented_parameters(const dealii::ParameterHandler &prm,
                              std::ostream                   &out);

  /// How the parameters a run started with (@p started, the ShortPRM text
  /// kept in its parameters.prm) differ from @p now, one "Section/Name:
  /// X when the run started, Y now" item per difference (at most
  /// @p max_items, then "..."), or "" when they agree. A parameter the code
  /// gained since the run started agrees when it is at its default in
  /// @p defaults (the ShortPRM text of a freshly declared handler), or at
  /// its entry in values_before_they_existed() when the default changed
  /// what the code did: a campaign stays resumable across code versions
  /// that add options, and never mixes two models.
  std::string
  parameter_differences(const std::string &started,
                        const std::string &now,
                        const std::string &defaults,
                        std::size_t        max_items = 5);

  /// "Section/Name" -> the value a run that predates the parameter ran
  /// with, for parameters whose default differs from it.
  const std::map<std::string, std::string> &
  values_before_they_existed();

  /// The parameters in effect, in ShortPRM syntax (what a run records
  /// in its parameters.prm and --resume compares).
  std::string
  parameters_text(const dealii::ParameterHandler &prm);

  /// "a/b" for a subsection path.
  std::string
  join(const std::vector<std::string> &subsection);

  /// The entries of top-level subsection @p name of @p prm as a parameter
  /// file of their own (a ShortPRM print, de-indented): a nested verb's
  /// file (verify's DEM flow, on-the-fly calibration's micro cell).
  std::string
  subsection_text(const dealii::ParameterHandler &prm, const std::string &name);
} // namespace cohflow::apps
