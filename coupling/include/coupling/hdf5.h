#pragma once

// A small RAII layer over the HDF5 C API: files, groups, 1D/2D datasets of
// doubles and ints, string and numeric attributes. Every failure becomes an
// hdf5::Error naming the file and the object; HDF5's own error printing is
// switched off so that a user sees one clear message, not a stack dump.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace cohflow::coupling::hdf5
{
  class Error : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// An owned HDF5 identifier, closed with the matching H5?close.
  class Handle
  {
  public:
    using Closer = int (*)(std::int64_t);

    Handle() = default;
    Handle(std::int64_t id, Closer close);
    Handle(Handle &&other) noexcept;
    Handle &
    operator=(Handle &&other) noexcept;
    Handle(const Handle &) = delete;
    Handle &
    operator=(const Handle &) = delete;
    ~Handle();

    std::int64_t
    id() const
    {
      return value;
    }

  private:
    std::int64_t value  = -1;
    Closer       closer = nullptr;
  };

  /// A group (the file's root group included). Names are relative to it.
  class Group
  {
  public:
    Group
    create_group(const std::string &name) const;

    /// Throws Error if there is no such group.
    Group
    open_group(const std::string &name) const;

    /// Whether a link (group or dataset) of this name exists.
    bool
    has(const std::string &name) const;

    /// Names of the links in this group, in name order.
    std::vector<std::string>
    children() const;

    void
    write(const std::string &name, const std::vector<double> &values) const;

    void
    write(const std::string &name, const std::vector<int> &values) const;

    /// A row-major rows x cols dataset.
    void
    write_matrix(const std::string         &name,
                 std::size_t                rows,
                 std::size_t                cols,
                 const std::vector<double> &values) const;

    std::vector<double>
    read_doubles(const std::string &name) const;

    std::vector<int>
    read_ints(const std::string &name) const;

    /// Dimensions of a dataset.
    std::vector<std::size_t>
    shape(const std::string &name) const;

    void
    set_attribute(const std::string &name, const std::string &value) const;

    void
    set_attribute(const std::string &name, const char *value) const
    {
      set_attribute(name, std::string(value));
    }

    void
    set_attribute(const std::string &name, double value) const;

    void
    set_attribute(const std::string &name, long long value) const;

    void
    set_attribute(const std::string &name, int value) const
    {
      set_attribute(name, static_cast<long long>(value));
    }

    void
    set_attribute(const std::string &name, bool value) const
    {
      set_attribute(name, static_cast<long long>(value));
    }

    bool
    has_attribute(const std::string &name) const;

    std::string
    string_attribute(const std::string &name) const;

    double
    double_attribute(const std::string &name) const;

    long long
    int_attribute(const std::string &name) const;

    /// "file.h5:/path/of/group", for messages.
    std::string
    where() const;

  protected:
    Group(std::shared_ptr<const Handle>      file,
          std::shared_ptr<const std::string> file_name,
          Handle                             group,
          std::string                        path);

    [[noreturn]] void
    fail(const std::string &what) const;

    std::shared_ptr<const Handle>      file_handle; ///< keeps the file open
    std::shared_ptr<const std::string> file_name;
    std::shared_ptr<Handle>            handle;
    std::string                        path;
  };

  /// The version of @p path's HDF5 superblock, read from its bytes without
  /// letting HDF5 decode the file; none if it has no HDF5 signature. From
  /// version 2 (the 1.8 format, which File::create writes) every metadata
  /// block carries a checksum.
  std::optional<int>
  superblock_version(const std::filesystem::path &path);

  class File : public Group
  {
  public:
    /// A new file, built in memory and written to @p path (replacing
    /// what is there) by close(); without close() nothing is written.
    static File
    create(const std::filesystem::path &path);

    /// Opens an existing file read-only. Throws Error naming the file if it
    /// does not exist or is not an HDF5 file.
    static File
    open(const std::filesystem::path &path);

    /// Checks the root attributes `format` == @p format and
    /// `format_version` <= @p max_version: throws Error("... is not a
    /// <format> file ...") for a foreign HDF5 file.
    void
    require_format(const std::string &format, long long max_version) const;

    /// Closes the file; a created one is written to its path first, and
    /// a failed write (a full disk) throws OutputError with the system's
    /// reason.
    void
    close();

  private:
    using Group::Group;

    std::filesystem::path target; ///< where close() writes a created file
  };
} // namespace cohflow::coupling::hdf5
