#pragma once

// Raw binary (de)serialization for checkpoints: values are written with
// their in-memory bytes, so a reloaded double is the same double and a
// resumed run is bit-identical. Not a portable exchange format.

#include <cstdint>
#include <initializer_list>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace cohflow::dem::binary
{
  template <typename T>
  void
  write(std::ostream &out, const T &value)
  {
    static_assert(std::is_trivially_copyable_v<T>);
    out.write(reinterpret_cast<const char *>(&value), sizeof(T));
  }

  template <typename T>
  void
  read(std::istream &in, T &value)
  {
    static_assert(std::is_trivially_copyable_v<T>);
    in.read(reinterpret_cast<char *>(&value), sizeof(T));
    if (!in)
      throw std::runtime_error("checkpoint: unexpected end of data");
  }

  /// A whole struct, preceded by its size so that a checkpoint of a build
  /// with another layout is refused instead of misread.
  template <typename T>
  void
  write_struct(std::ostream &out, const T &value)
  {
    write(out, static_cast<std::uint32_t>(sizeof(T)));
    write(out, value);
  }

  template <typename T>
  void
  read_struct(std::istream &in, T &value)
  {
    std::uint32_t size = 0;
    read(in, size);
    if (size != sizeof(T))
      throw std::runtime_error(
        "checkpoint: written by a build with another data layout");
    read(in, value);
  }

  template <typename T>
  void
  write(std::ostream &out, const std::vector<T> &values)
  {
    write(out, static_cast<std::uint64_t>(values.size()));
    out.write(reinterpret_cast<const char *>(values.data()),
              values.size() * sizeof(T));
  }

  template <typename T>
  void
  read(std::istream &in, std::vector<T> &values)
  {
    std::uint64_t size = 0;
    read(in, size);
    if (size > (std::uint64_t(1) << 40) / sizeof(T))
      throw std::runtime_error("checkpoint: implausible array size");
    values.resize(size);
    in.read(reinterpret_cast<char *>(values.data()), size * sizeof(T));
    if (!in)
      throw std::runtime_error("checkpoint: unexpected end of data");
  }

  inline void
  write(std::ostream &out, const std::string &text)
  {
    write(out, std::vector<char>(text.begin(), text.end()));
  }

  inline void
  read(std::istream &in, std::string &text)
  {
    std::vector<char> chars;
    read(in, chars);
    text.assign(chars.begin(), chars.end());
  }

  /// A tag that identifies a section; a mismatch means a foreign or
  /// corrupt checkpoint.
  inline void
  write_tag(std::ostream &out, const std::string &tag)
  {
    write(out, tag);
  }

  /// Reads a tag that must be one of @p tags (the current version first,
  /// then the older ones still read); returns its index.
  inline std::size_t
  expect_tag_among(std::istream &in, std::initializer_list<std::string> tags)
  {
    std::string found;
    read(in, found);
    std::size_t index = 0;
    for (const auto &tag : tags)
      if (found == tag)
        return index;
      else
        ++index;
    throw std::runtime_error("checkpoint: expected section '" + *tags.begin() +
                             "', found '" + found.substr(0, 40) + "'");
  }

  inline void
  expect_tag(std::istream &in, const std::string &tag)
  {
    expect_tag_among(in, {tag});
  }
} // namespace cohflow::dem::binary
