// property_tree's JSON parser pulls in boost/bind.hpp, whose deprecation
// message fires unless this is defined before the first boost header.
#define BOOST_BIND_GLOBAL_PLACEHOLDERS

#include "parameter_file.h"

#include <boost/property_tree/json_parser.hpp>
#include <boost/property_tree/ptree.hpp>

#include <dem/adhesion_rule.h>

#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>

namespace cohflow::apps
{
  namespace
  {
    std::string
    trim(const std::string &s)
    {
      const auto first = s.find_first_not_of(" \t\r");
      if (first == std::string::npos)
        return "";
      const auto last = s.find_last_not_of(" \t\r");
      return s.substr(first, last - first + 1);
    }

    // Collapses the multi-line layout of deal.II's exception text.
    std::string
    one_line(const std::string &s)
    {
      std::istringstream in(s);
      std::string        word, out;
      while (in >> word)
        out += (out.empty() ? "" : " ") + word;
      return out;
    }

    // Walks a .prm file and calls visit(line_number, subsection, text) for
    // every line, with comments stripped.
    template <typename Visitor>
    void
    walk_prm(const std::filesystem::path &file, Visitor visit)
    {
      std::ifstream            in(file);
      std::vector<std::string> path;
      std::string              raw;
      unsigned int             n = 0;
      static const std::regex  subsection_re(R"(^subsection\s+(.*)$)");
      while (std::getline(in, raw))
        {
          ++n;
          const std::string text = trim(raw.substr(0, raw.find('#')));
          std::smatch       m;
          if (std::regex_match(text, m, subsection_re))
            path.push_back(trim(m[1]));
          else if (text == "end" && !path.empty())
            path.pop_back();
          if (!visit(n, path, text))
            return;
        }
    }

    // deal.II stores names mangled (non-alphanumerics as _XX in hex).
    std::string
    demangle(const std::string &s)
    {
      std::string out;
      for (std::size_t i = 0; i < s.size(); ++i)
        if (s[i] == '_' && i + 2 < s.size())
          {
            out +=
              static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
            i += 2;
          }
        else
          out += s[i];
      return out;
    }

    void
    print_tree(const boost::property_tree::ptree &tree,
               const std::string                 &indent,
               std::ostream                      &out)
    {
      bool first = true;
      for (const auto &[key, node] : tree)
        {
          if (!first)
            out << '\n';
          first                  = false;
          const std::string name = demangle(key);
          if (node.count("value") > 0)
            {
              std::istringstream doc(
                node.get<std::string>("documentation", ""));
              for (std::string line; std::getline(doc, line);)
                out << indent << "# " << line << '\n';
              out << indent << "# Allowed: "
                  << one_line(node.get<std::string>("pattern_description", ""))
                  << '\n'
                  << indent << "set " << name << " = "
                  << node.get<std::string>("value") << '\n';
            }
          else
            {
              out << indent << "subsection " << name << '\n';
              print_tree(node, indent + "  ", out);
              out << indent << "end\n";
            }
        }
    }
  } // namespace

  void
  print_documented_parameters(const dealii::ParameterHandler &prm,
                              std::ostream                   &out)
  {
    std::stringstream json;
    prm.print_parameters(json,
                         dealii::ParameterHandler::OutputStyle(
                           dealii::ParameterHandler::JSON |
                           dealii::ParameterHandler::KeepDeclarationOrder));
    boost::property_tree::ptree tree;
    boost::property_tree::read_json(json, tree);
    print_tree(tree, "", out);
  }

  std::string
  join(const std::vector<std::string> &subsection)
  {
    std::string out;
    for (const auto &s : subsection)
      out += (out.empty() ? "" : "/") + s;
    return out;
  }

  namespace
  {
    /// Calls visit(line_number, subsection, entry) for every `set` line of
    /// a .prm file (the entry's name with its white space folded).
    template <typename Visitor>
    void
    walk_set_lines(const std::filesystem::path &file, Visitor visit)
    {
      static const std::regex set_re(R"(^set\s+(.*?)\s*=.*$)");
      walk_prm(file,
               [&](unsigned int                    n,
                   const std::vector<std::string> &path,
                   const std::string              &text) {
                 std::smatch m;
                 if (std::regex_match(text, m, set_re))
                   visit(n, path, one_line(m[1]));
                 return true;
               });
    }

    /// A file that sets nothing would run every default (for `shear`, an
    /// 8000-disk cell for hours) without a word: refused.
    ParameterFileError
    nothing_set(const std::filesystem::path &file, const std::string &verb)
    {
      return ParameterFileError(
        "parameter file '" + file.string() +
        "' sets no parameter (it is empty or only comments): refused "
        "rather than running every default; `cohflow " +
        verb + " --print-parameters > " + file.string() +
        "` writes a complete one to start from");
    }

    /// A .prm file that sets nothing is refused (nothing_set()), as is
    /// an entry set twice (deal.II silently takes the last).
    void
    refuse_empty_or_repeated_entries(const std::filesystem::path &file,
                                     const std::string           &verb)
    {
      std::map<std::string, unsigned int> first_line;
      walk_set_lines(file,
                     [&](unsigned int                    n,
                         const std::vector<std::string> &path,
                         const std::string              &entry) {
                       auto key = path;
                       key.push_back(entry);
                       const auto [at, fresh] =
                         first_line.emplace(join(key), n);
                       if (!fresh)
                         throw ParameterFileError(
                           "error in parameter file " + file.string() + ":" +
                           std::to_string(n) + ": parameter '" + join(key) +
                           "' is set again (first at line " +
                           std::to_string(at->second) +
                           "); only the last would count: keep one");
                     });
      if (first_line.empty())
        throw nothing_set(file, verb);
    }

    /// A JSON parameter file's tree; none for one that is not valid JSON
    /// (deal.II's parser then says why).
    std::optional<boost::property_tree::ptree>
    json_tree(const std::filesystem::path &file)
    {
      boost::property_tree::ptree tree;
      try
        {
          boost::property_tree::read_json(file.string(), tree);
        }
      catch (const boost::property_tree::json_parser_error &)
        {
          return std::nullopt;
        }
      return tree;
    }

    /// The number of values @p tree sets (its leaves).
    std::size_t
    n_json_values(const boost::property_tree::ptree &tree)
    {
      std::size_t n = 0;
      for (const auto &child : tree)
        n += child.second.empty() ? 1 : n_json_values(child.second);
      return n;
    }

    /// "Subsection/Entry" of the first key set twice in one object of
    /// @p tree ("" if none): JSON allows it, and only the last would count.
    std::string
    repeated_json_key(const boost::property_tree::ptree &tree,
                      const std::string                 &path = "")
    {
      std::set<std::string> seen;
      for (const auto &[key, child] : tree)
        {
          const std::string here = path.empty() ? key : path + "/" + key;
          if (!seen.insert(key).second)
            return here;
          if (const auto inner = repeated_json_key(child, here); !inner.empty())
            return inner;
        }
      return "";
    }

    void
    refuse_empty_or_repeated_json_values(const std::filesystem::path &file,
                                         const std::string           &verb)
    {
      const auto tree = json_tree(file);
      if (!tree)
        return;
      if (n_json_values(*tree) == 0)
        throw nothing_set(file, verb);
      if (const auto key = repeated_json_key(*tree); !key.empty())
        throw ParameterFileError("parameter file '" + file.string() + "': '" +
                                 key +
                                 "' is set twice; only the last would "
                                 "count: keep one");
    }
  } // namespace

  unsigned int
  line_of_entry(const std::filesystem::path    &file,
                const std::vector<std::string> &subsection,
                const std::string              &entry)
  {
    unsigned int found = 0;
    walk_set_lines(file,
                   [&](unsigned int                    n,
                       const std::vector<std::string> &path,
                       const std::string              &name) {
                     if (path == subsection && name == one_line(entry))
                       found = n; // the last assignment wins, as in deal.II
                   });
    return found;
  }

  std::vector<std::string>
  subsection_at_line(const std::filesystem::path &file, unsigned int line)
  {
    // The path in effect for the line is the one left by the line before
    // it (a `subsection X` line itself belongs to the parent).
    std::vector<std::string> at;
    if (line <= 1)
      return at;
    walk_prm(file,
             [&](unsigned int                    n,
                 const std::vector<std::string> &path,
                 const std::string &) {
               at = path;
               return n + 1 < line;
             });
    return at;
  }

  void
  parse_parameter_file(dealii::ParameterHandler    &prm,
                       const std::filesystem::path &file,
                       const std::string           &verb)
  {
    if (!std::filesystem::is_regular_file(file))
      throw ParameterFileError("parameter file '" + file.string() +
                               "' does not exist or is not a file");
    if (file.extension() != ".json")
      refuse_empty_or_repeated_entries(file, verb);
    else if (!std::filesystem::is_empty(file)) // an empty one: below
      refuse_empty_or_repeated_json_values(file, verb);
    try
      {
        prm.parse_input(file.string(),
                        "",
                        /*skip_undefined=*/false,
                        /*assert_mandatory_entries_are_found=*/true);
      }
    catch (const dealii::ExceptionBase &e)
      {
        std::ostringstream info;
        e.print_info(info);
        std::string message = one_line(info.str());
        // deal.II names the line; add the subsection it is in.
        static const std::regex line_re(R"(Line <(\d+)>)");
        std::smatch             m;
        if (std::regex_search(message, m, line_re))
          {
            const auto path = subsection_at_line(file, std::stoul(m[1].str()));
            if (!path.empty())
              message += " (in subsection '" + join(path) + "')";
          }
        throw ParameterFileError("error in parameter file '" + file.string() +
                                 "': " + message);
      }
  }

  ParameterFileError
  locate(const ParameterError &error, const std::filesystem::path &file)
  {
    const unsigned int line =
      line_of_entry(file, error.subsection, error.entry);
    std::string where = file.string();
    where += line > 0 ? ":" + std::to_string(line) : " (default value)";
    const std::string name = error.subsection.empty() ?
                               error.entry :
                               join(error.subsection) + "/" + error.entry;
    return ParameterFileError("error in parameter file " + where +
                              ": parameter '" + name + "': " + error.what());
  }
  namespace
  {
    /// "Section/Name" -> value of a ShortPRM text.
    std::map<std::string, std::string>
    entries_of(const std::string &text)
    {
      std::map<std::string, std::string> entries;
      std::vector<std::string>           path;
      std::istringstream                 in(text);
      std::string                        line;
      while (std::getline(in, line))
        {
          line = trim(line);
          if (line.rfind("subsection ", 0) == 0)
            path.push_back(trim(line.substr(11)));
          else if (line == "end" && !path.empty())
            path.pop_back();
          else if (line.rfind("set ", 0) == 0)
            {
              const auto eq = line.find('=');
              if (eq == std::string::npos)
                continue;
              auto key = path;
              key.push_back(trim(line.substr(4, eq - 4)));
              entries[join(key)] = trim(line.substr(eq + 1));
            }
        }
      return entries;
    }
  } // namespace

  const std::map<std::string, std::string> &
  values_before_they_existed()
  {
    // Parameters whose default is not what the code did before they were
    // declared: a run started then ran with the value here.
    static const std::map<std::string, std::string> values{
      {"Numerics/Adhesion rule",
       dem::name_of(dem::adhesion_rule_before_rules_existed)}};
    return values;
  }

  std::string
  parameter_differences(const std::string &started,
                        const std::string &now,
                        const std::string &defaults,
                        std::size_t        max_items)
  {
    const auto then = entries_of(started), current = entries_of(now),
               fresh = entries_of(defaults);
    std::vector<std::string> items;
    for (const auto &[key, value] : current)
      {
        const auto old = then.find(key);
        if (old == then.end())
          {
            const auto before = values_before_they_existed().find(key);
            const auto d      = fresh.find(key);
            if (before != values_before_they_existed().end() ?
                  before->second != value :
                  (d == fresh.end() || d->second != value))
              items.push_back(key + ": not a parameter when the run started, " +
                              value + " now");
          }
        else if (old->second != value)
          items.push_back(key + ": " + old->second + " when the run started, " +
                          value + " now");
      }
    for (const auto &[key, value] : then)
      if (current.count(key) == 0)
        items.push_back(key + ": " + value +
                        " when the run started, no longer a parameter");
    std::string out;
    for (std::size_t k = 0; k < items.size() && k < max_items; ++k)
      out += (out.empty() ? "" : "; ") + items[k];
    if (items.size() > max_items)
      out += "; ...";
    return out;
  }

  std::string
  subsection_text(const dealii::ParameterHandler &prm, const std::string &name)
  {
    std::ostringstream all;
    prm.print_parameters(all, dealii::ParameterHandler::ShortPRM);
    std::istringstream in(all.str());
    std::ostringstream out;
    bool               inside = false;
    for (std::string line; std::getline(in, line);)
      if (!inside)
        inside = line == "subsection " + name;
      else if (line == "end")
        break;
      else
        out << (line.rfind("  ", 0) == 0 ? line.substr(2) : line) << "\n";
    return out.str();
  }

  std::string
  parameters_text(const dealii::ParameterHandler &prm)
  {
    std::ostringstream out;
    prm.print_parameters(out, dealii::ParameterHandler::ShortPRM);
    return out.str();
  }
} // namespace cohflow::apps
