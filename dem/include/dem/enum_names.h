#pragma once

// Names of the engine's enums: what parameter files, checkpoints, run logs
// and results call each value. An enum gets names by a specialisation of
// EnumNames next to it, holding
//   static constexpr const char *noun;  // e.g. "adhesion rule", for messages
//   static ... rows();                  // its rows, each with .value, .name
// and everything else (the name of a value, the value of a name, the list
// of names for a parameter's options) comes from those rows.

#include <stdexcept>
#include <string>

namespace cohflow::dem
{
  template <typename Enum>
  struct EnumNames;

  /// A row of an EnumNames table (a table may use a larger row).
  template <typename Enum>
  struct NamedValue
  {
    Enum        value;
    const char *name;
  };

  template <typename Enum>
  bool
  is_named(Enum value)
  {
    for (const auto &row : EnumNames<Enum>::rows())
      if (row.value == value)
        return true;
    return false;
  }

  template <typename Enum>
  std::string
  name_of(Enum value)
  {
    for (const auto &row : EnumNames<Enum>::rows())
      if (row.value == value)
        return row.name;
    throw std::invalid_argument(std::string("name_of: not a named ") +
                                EnumNames<Enum>::noun);
  }

  /// Every name in table order, e.g. "none|conjugate gradient" with "|"
  /// (a ParameterHandler selection).
  template <typename Enum>
  std::string
  names_of(const std::string &separator)
  {
    std::string names;
    for (const auto &row : EnumNames<Enum>::rows())
      names += (names.empty() ? "" : separator) + row.name;
    return names;
  }

  /// Inverse of name_of(); throws std::invalid_argument listing the names.
  template <typename Enum>
  Enum
  value_named(const std::string &name)
  {
    for (const auto &row : EnumNames<Enum>::rows())
      if (name == row.name)
        return row.value;
    throw std::invalid_argument("unknown " +
                                std::string(EnumNames<Enum>::noun) + " \"" +
                                name + "\" (" + names_of<Enum>(" | ") + ")");
  }
} // namespace cohflow::dem
