#pragma once

// The few JSON pieces the summaries are written with (no JSON library:
// the summaries are flat and write-only).

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

namespace cohflow::coupling::json
{
  /// 12 significant digits; NaN and infinities as null (valid JSON).
  inline std::string
  number(double x)
  {
    if (!std::isfinite(x))
      return "null";
    char text[32];
    std::snprintf(text, sizeof text, "%.12g", x);
    return text;
  }

  inline std::string
  quoted(const std::string &s)
  {
    std::string out = "\"";
    for (const char c : s)
      if (c == '"' || c == '\\')
        out += std::string("\\") + c;
      else if (c == '\n')
        out += "\\n";
      else
        out += c;
    return out + "\"";
  }

  inline std::string
  boolean(bool b)
  {
    return b ? "true" : "false";
  }

  /// The number of the first member "key": ... in @p text (a summary this
  /// project wrote: flat keys are unique), NaN for null. Throws
  /// std::runtime_error when the key is absent or not a number.
  inline double
  find_number(const std::string &text, const std::string &key)
  {
    const std::string quoted_key = "\"" + key + "\":";
    const auto        at         = text.find(quoted_key);
    if (at == std::string::npos)
      throw std::runtime_error("no \"" + key + "\" in the summary");
    std::size_t k = at + quoted_key.size();
    while (k < text.size() && text[k] == ' ')
      ++k;
    if (text.compare(k, 4, "null") == 0)
      return std::numeric_limits<double>::quiet_NaN();
    std::size_t used = 0;
    try
      {
        const double x = std::stod(text.substr(k, 40), &used);
        return x;
      }
    catch (const std::exception &)
      {
        throw std::runtime_error("\"" + key + "\" is not a number");
      }
  }

  /// The string of the first member "key": "..." in @p text (no escapes
  /// but \" and \\ expected). Throws std::runtime_error when absent.
  inline std::string
  find_string(const std::string &text, const std::string &key)
  {
    const std::string quoted_key = "\"" + key + "\": \"";
    const auto        at         = text.find(quoted_key);
    if (at == std::string::npos)
      throw std::runtime_error("no string \"" + key + "\" in the summary");
    std::string out;
    for (std::size_t k = at + quoted_key.size(); k < text.size(); ++k)
      {
        if (text[k] == '\\' && k + 1 < text.size())
          {
            const char next = text[++k];
            out += next == 'n' ? '\n' : next;
          }
        else if (text[k] == '"')
          return out;
        else
          out += text[k];
      }
    throw std::runtime_error("unterminated string \"" + key + "\"");
  }
} // namespace cohflow::coupling::json
