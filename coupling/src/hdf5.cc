#include <coupling/hdf5.h>
#include <coupling/output_directory.h>

#include <hdf5.h>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <utility>

namespace cohflow::coupling::hdf5
{
  namespace
  {
    // HDF5 prints a stack of errors to stderr by default; every failure is
    // reported through an exception instead.
    void
    silence_hdf5()
    {
      static const bool done = [] {
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
        return true;
      }();
      (void)done;
    }

    Handle
    dataspace(const std::vector<hsize_t> &dims)
    {
      return Handle(H5Screate_simple(int(dims.size()), dims.data(), nullptr),
                    H5Sclose);
    }

    Handle
    string_type(std::size_t length)
    {
      Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(type.id(), std::max<std::size_t>(1, length));
      H5Tset_strpad(type.id(), H5T_STR_NULLPAD);
      return type;
    }

    // Bob Jenkins' lookup3 hash of bytes (hashlittle, 2006, public domain),
    // byte by byte as HDF5 computes its metadata checksums.
    std::uint32_t
    lookup3(const unsigned char *key, std::size_t length)
    {
      const auto rot = [](std::uint32_t x, int k) {
        return (x << k) | (x >> (32 - k));
      };
      std::uint32_t a, b, c;
      a = b = c       = 0xdeadbeef + std::uint32_t(length);
      const auto word = [&key](std::size_t at, std::size_t n) {
        std::uint32_t w = 0;
        for (std::size_t k = 0; k < n; ++k)
          w += std::uint32_t(key[at + k]) << (8 * k);
        return w;
      };
      while (length > 12)
        {
          a += word(0, 4);
          b += word(4, 4);
          c += word(8, 4);
          a -= c, a ^= rot(c, 4), c += b;
          b -= a, b ^= rot(a, 6), a += c;
          c -= b, c ^= rot(b, 8), b += a;
          a -= c, a ^= rot(c, 16), c += b;
          b -= a, b ^= rot(a, 19), a += c;
          c -= b, c ^= rot(b, 4), b += a;
          length -= 12;
          key += 12;
        }
      if (length == 0)
        return c;
      a += word(0, std::min<std::size_t>(length, 4));
      if (length > 4)
        b += word(4, std::min<std::size_t>(length - 4, 4));
      if (length > 8)
        c += word(8, length - 8);
      c ^= b, c -= rot(b, 14);
      a ^= c, a -= rot(c, 11);
      b ^= a, b -= rot(a, 25);
      c ^= b, c -= rot(b, 16);
      a ^= c, a -= rot(c, 4);
      b ^= a, b -= rot(a, 14);
      c ^= b, c -= rot(b, 24);
      return c;
    }

    // H5Fget_file_image (HDF5 1.10.8) clears the superblock's "open for
    // writing" flag in the image without updating the superblock's
    // checksum, so HDF5 refuses the image it wrote. Recompute it: a
    // version 2 or 3 superblock is 12 bytes, four addresses, then the
    // checksum of all that.
    void
    reseal_superblock(std::string &image)
    {
      const auto *bytes = reinterpret_cast<const unsigned char *>(image.data());
      if (image.size() < 12 || (bytes[8] != 2 && bytes[8] != 3))
        return;
      const std::size_t covered = 12 + 4 * std::size_t(bytes[9]);
      if (image.size() < covered + 4)
        return;
      const std::uint32_t sum = lookup3(bytes, covered);
      for (int k = 0; k < 4; ++k)
        image[covered + k] = char((sum >> (8 * k)) & 0xff);
    }

    herr_t
    collect_name(hid_t, const char *name, const H5L_info_t *, void *names)
    {
      static_cast<std::vector<std::string> *>(names)->emplace_back(name);
      return 0;
    }
  } // namespace

  Handle::Handle(std::int64_t id, Closer close)
    : value(id)
    , closer(close)
  {}

  Handle::Handle(Handle &&other) noexcept
    : value(std::exchange(other.value, -1))
    , closer(other.closer)
  {}

  Handle &
  Handle::operator=(Handle &&other) noexcept
  {
    if (this != &other)
      {
        if (value >= 0 && closer)
          closer(value);
        value  = std::exchange(other.value, -1);
        closer = other.closer;
      }
    return *this;
  }

  Handle::~Handle()
  {
    if (value >= 0 && closer)
      closer(value);
  }

  Group::Group(std::shared_ptr<const Handle>      file,
               std::shared_ptr<const std::string> file_name,
               Handle                             group,
               std::string                        path)
    : file_handle(std::move(file))
    , file_name(std::move(file_name))
    , handle(std::make_shared<Handle>(std::move(group)))
    , path(std::move(path))
  {}

  std::string
  Group::where() const
  {
    return *file_name + ":" + path;
  }

  void
  Group::fail(const std::string &what) const
  {
    throw Error("HDF5 file '" + *file_name + "', group '" + path +
                "': " + what);
  }

  namespace
  {
    std::string
    child_path(const std::string &parent, const std::string &name)
    {
      return parent == "/" ? "/" + name : parent + "/" + name;
    }
  } // namespace

  Group
  Group::create_group(const std::string &name) const
  {
    Handle g(H5Gcreate2(handle->id(),
                        name.c_str(),
                        H5P_DEFAULT,
                        H5P_DEFAULT,
                        H5P_DEFAULT),
             H5Gclose);
    if (g.id() < 0)
      fail("cannot create group '" + name + "'");
    return Group(file_handle, file_name, std::move(g), child_path(path, name));
  }

  Group
  Group::open_group(const std::string &name) const
  {
    if (!has(name))
      fail("has no group '" + name + "'");
    Handle g(H5Gopen2(handle->id(), name.c_str(), H5P_DEFAULT), H5Gclose);
    if (g.id() < 0)
      fail("'" + name + "' is not a group");
    return Group(file_handle, file_name, std::move(g), child_path(path, name));
  }

  bool
  Group::has(const std::string &name) const
  {
    return H5Lexists(handle->id(), name.c_str(), H5P_DEFAULT) > 0;
  }

  std::vector<std::string>
  Group::children() const
  {
    std::vector<std::string> names;
    hsize_t                  index = 0;
    if (H5Literate(handle->id(),
                   H5_INDEX_NAME,
                   H5_ITER_INC,
                   &index,
                   collect_name,
                   &names) < 0)
      fail("cannot list the group");
    return names;
  }

  namespace
  {
    template <typename T>
    void
    write_dataset(hid_t                                           location,
                  const std::string                              &name,
                  const std::vector<hsize_t>                     &dims,
                  hid_t                                           type,
                  const T                                        *data,
                  const std::function<void(const std::string &)> &fail)
    {
      const Handle space = dataspace(dims);
      const Handle set(H5Dcreate2(location,
                                  name.c_str(),
                                  type,
                                  space.id(),
                                  H5P_DEFAULT,
                                  H5P_DEFAULT,
                                  H5P_DEFAULT),
                       H5Dclose);
      if (set.id() < 0)
        fail("cannot create dataset '" + name + "'");
      if (H5Dwrite(set.id(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
        fail("cannot write dataset '" + name + "'");
    }
  } // namespace

  void
  Group::write(const std::string &name, const std::vector<double> &values) const
  {
    write_dataset(handle->id(),
                  name,
                  {values.size()},
                  H5T_NATIVE_DOUBLE,
                  values.data(),
                  [this](const std::string &w) { fail(w); });
  }

  void
  Group::write(const std::string &name, const std::vector<int> &values) const
  {
    write_dataset(handle->id(),
                  name,
                  {values.size()},
                  H5T_NATIVE_INT,
                  values.data(),
                  [this](const std::string &w) { fail(w); });
  }

  void
  Group::write_matrix(const std::string         &name,
                      std::size_t                rows,
                      std::size_t                cols,
                      const std::vector<double> &values) const
  {
    if (values.size() != rows * cols)
      fail("matrix '" + name + "' has " + std::to_string(values.size()) +
           " values for " + std::to_string(rows) + " x " +
           std::to_string(cols));
    write_dataset(handle->id(),
                  name,
                  {rows, cols},
                  H5T_NATIVE_DOUBLE,
                  values.data(),
                  [this](const std::string &w) { fail(w); });
  }

  std::vector<std::size_t>
  Group::shape(const std::string &name) const
  {
    if (!has(name))
      fail("has no dataset '" + name + "'");
    const Handle set(H5Dopen2(handle->id(), name.c_str(), H5P_DEFAULT),
                     H5Dclose);
    if (set.id() < 0)
      fail("'" + name + "' is not a dataset");
    const Handle space(H5Dget_space(set.id()), H5Sclose);
    const int    rank = H5Sget_simple_extent_ndims(space.id());
    if (rank < 0)
      fail("cannot read the shape of '" + name + "'");
    std::vector<hsize_t> dims(rank);
    H5Sget_simple_extent_dims(space.id(), dims.data(), nullptr);
    return {dims.begin(), dims.end()};
  }

  namespace
  {
    template <typename T>
    std::vector<T>
    read_dataset(hid_t                                           location,
                 const std::string                              &name,
                 hid_t                                           memory_type,
                 H5T_class_t                                     expected_class,
                 std::size_t                                     n,
                 const std::function<void(const std::string &)> &fail)
    {
      const Handle set(H5Dopen2(location, name.c_str(), H5P_DEFAULT), H5Dclose);
      const Handle type(H5Dget_type(set.id()), H5Tclose);
      if (H5Tget_class(type.id()) != expected_class)
        fail("dataset '" + name + "' has the wrong element type");
      // A damaged shape can claim more elements than the file holds
      // (gigabytes from a flipped byte): the tables are written
      // uncompressed, so their data occupy at least n elements of storage.
      // The storage size is read from the header too: it must fit in the
      // file.
      const hsize_t stored    = H5Dget_storage_size(set.id());
      hsize_t       file_size = 0;
      {
        const Handle file(H5Iget_file_id(set.id()), H5Fclose);
        H5Fget_filesize(file.id(), &file_size);
      }
      if (n > 0 && (n > stored || stored / n < H5Tget_size(type.id()) ||
                    stored > file_size))
        fail("dataset '" + name + "' claims " + std::to_string(n) +
             " elements but stores " + std::to_string(stored) +
             " bytes (corrupt)");
      std::vector<T> values(n);
      if (n > 0 && H5Dread(set.id(),
                           memory_type,
                           H5S_ALL,
                           H5S_ALL,
                           H5P_DEFAULT,
                           values.data()) < 0)
        fail("cannot read dataset '" + name + "'");
      return values;
    }

    /// The product of @p dims, or the largest size_t if it overflows (a
    /// damaged shape; read_dataset() then refuses it).
    std::size_t
    n_elements(const std::vector<std::size_t> &dims)
    {
      std::size_t n = 1;
      for (const auto d : dims)
        {
          if (d != 0 && n > std::numeric_limits<std::size_t>::max() / d)
            return std::numeric_limits<std::size_t>::max();
          n *= d;
        }
      return n;
    }
  } // namespace

  std::vector<double>
  Group::read_doubles(const std::string &name) const
  {
    return read_dataset<double>(handle->id(),
                                name,
                                H5T_NATIVE_DOUBLE,
                                H5T_FLOAT,
                                n_elements(shape(name)),
                                [this](const std::string &w) { fail(w); });
  }

  std::vector<int>
  Group::read_ints(const std::string &name) const
  {
    return read_dataset<int>(handle->id(),
                             name,
                             H5T_NATIVE_INT,
                             H5T_INTEGER,
                             n_elements(shape(name)),
                             [this](const std::string &w) { fail(w); });
  }

  namespace
  {
    // Replaces an existing attribute: the last value set wins.
    Handle
    new_attribute(hid_t              location,
                  const std::string &name,
                  hid_t              type,
                  hid_t              space)
    {
      if (H5Aexists(location, name.c_str()) > 0)
        H5Adelete(location, name.c_str());
      return Handle(
        H5Acreate2(
          location, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT),
        H5Aclose);
    }
  } // namespace

  void
  Group::set_attribute(const std::string &name, const std::string &value) const
  {
    const Handle type = string_type(value.size());
    const Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    const Handle attribute =
      new_attribute(handle->id(), name, type.id(), space.id());
    const std::string padded = value.empty() ? std::string(1, '\0') : value;
    if (attribute.id() < 0 ||
        H5Awrite(attribute.id(), type.id(), padded.data()) < 0)
      fail("cannot write attribute '" + name + "'");
  }

  void
  Group::set_attribute(const std::string &name, double value) const
  {
    const Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    const Handle attribute =
      new_attribute(handle->id(), name, H5T_NATIVE_DOUBLE, space.id());
    if (attribute.id() < 0 ||
        H5Awrite(attribute.id(), H5T_NATIVE_DOUBLE, &value) < 0)
      fail("cannot write attribute '" + name + "'");
  }

  void
  Group::set_attribute(const std::string &name, long long value) const
  {
    const Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    const Handle attribute =
      new_attribute(handle->id(), name, H5T_NATIVE_LLONG, space.id());
    if (attribute.id() < 0 ||
        H5Awrite(attribute.id(), H5T_NATIVE_LLONG, &value) < 0)
      fail("cannot write attribute '" + name + "'");
  }

  bool
  Group::has_attribute(const std::string &name) const
  {
    return H5Aexists(handle->id(), name.c_str()) > 0;
  }

  namespace
  {
    Handle
    open_attribute(hid_t                                           location,
                   const std::string                              &name,
                   H5T_class_t                                     expected,
                   const std::function<void(const std::string &)> &fail)
    {
      if (H5Aexists(location, name.c_str()) <= 0)
        fail("has no attribute '" + name + "'");
      Handle attribute(H5Aopen(location, name.c_str(), H5P_DEFAULT), H5Aclose);
      const Handle type(H5Aget_type(attribute.id()), H5Tclose);
      if (H5Tget_class(type.id()) != expected)
        fail("attribute '" + name + "' has the wrong type");
      return attribute;
    }
  } // namespace

  std::string
  Group::string_attribute(const std::string &name) const
  {
    const auto   fail_here = [this](const std::string &w) { fail(w); };
    const Handle attribute =
      open_attribute(handle->id(), name, H5T_STRING, fail_here);
    const Handle type(H5Aget_type(attribute.id()), H5Tclose);
    if (H5Tis_variable_str(type.id()) > 0)
      {
        char        *text = nullptr;
        const Handle memory(H5Tcopy(H5T_C_S1), H5Tclose);
        H5Tset_size(memory.id(), H5T_VARIABLE);
        if (H5Aread(attribute.id(), memory.id(), &text) < 0)
          fail("cannot read attribute '" + name + "'");
        std::string value = text ? text : "";
        H5free_memory(text);
        return value;
      }
    std::string value(H5Tget_size(type.id()), '\0');
    if (H5Aread(attribute.id(), type.id(), value.data()) < 0)
      fail("cannot read attribute '" + name + "'");
    value.erase(std::find(value.begin(), value.end(), '\0'), value.end());
    return value;
  }

  double
  Group::double_attribute(const std::string &name) const
  {
    const auto   fail_here = [this](const std::string &w) { fail(w); };
    const Handle attribute =
      open_attribute(handle->id(), name, H5T_FLOAT, fail_here);
    double value = 0;
    if (H5Aread(attribute.id(), H5T_NATIVE_DOUBLE, &value) < 0)
      fail("cannot read attribute '" + name + "'");
    return value;
  }

  long long
  Group::int_attribute(const std::string &name) const
  {
    const auto   fail_here = [this](const std::string &w) { fail(w); };
    const Handle attribute =
      open_attribute(handle->id(), name, H5T_INTEGER, fail_here);
    long long value = 0;
    if (H5Aread(attribute.id(), H5T_NATIVE_LLONG, &value) < 0)
      fail("cannot read attribute '" + name + "'");
    return value;
  }

  std::optional<int>
  superblock_version(const std::filesystem::path &path)
  {
    static constexpr char signature[] = "\x89HDF\r\n\x1a\n";
    std::ifstream         in(path, std::ios::binary);
    std::error_code       ec;
    const auto            size = std::filesystem::file_size(path, ec);
    if (!in || ec)
      return std::nullopt;
    // HDF5 looks for its signature at 0, 512, 1024, 2048, ... (after a
    // user block).
    std::uintmax_t at = 0;
    while (at + 9 <= size)
      {
        char head[9] = {};
        if (!in.seekg(std::streamoff(at)) || !in.read(head, sizeof head))
          break;
        if (std::equal(head, head + 8, signature))
          return static_cast<unsigned char>(head[8]);
        at = at == 0 ? 512 : 2 * at;
      }
    return std::nullopt;
  }

  // The file is built in memory (the core driver, no backing store) and
  // written by close() with an ordinary checked write: HDF5 never writes
  // to disk itself, so a full disk cannot leave it a file that it fails to
  // flush on every close, which crashed the process at exit (in H5F's
  // close callback at MPI_Finalize). The 1.8 format and later checksum
  // every metadata block (superblock, object headers and the attributes
  // in them, B-trees, heaps): a damaged file is refused by HDF5 instead
  // of decoded, which the earliest format, without checksums, cannot do
  // (docs/robustness.md).
  File
  File::create(const std::filesystem::path &path)
  {
    silence_hdf5();
    const Handle access(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    if (access.id() < 0 ||
        H5Pset_fapl_core(access.id(), 1 << 20, /*backing_store=*/0) < 0 ||
        H5Pset_libver_bounds(access.id(), H5F_LIBVER_V18, H5F_LIBVER_LATEST) <
          0)
      throw Error("cannot set up HDF5 file '" + path.string() + "'");
    auto file = std::make_shared<const Handle>(
      H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.id()),
      H5Fclose);
    if (file->id() < 0)
      throw Error("cannot create HDF5 file '" + path.string() + "'");
    Handle root(H5Gopen2(file->id(), "/", H5P_DEFAULT), H5Gclose);
    File   created(file,
                 std::make_shared<const std::string>(path.string()),
                 std::move(root),
                 "/");
    created.target = path;
    return created;
  }

  File
  File::open(const std::filesystem::path &path)
  {
    silence_hdf5();
    if (!std::filesystem::is_regular_file(path))
      throw Error("HDF5 file '" + path.string() + "' does not exist");
    if (H5Fis_hdf5(path.c_str()) <= 0)
      throw Error("'" + path.string() +
                  "' is not an HDF5 file (corrupt or of another format)");
    auto file = std::make_shared<const Handle>(
      H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (file->id() < 0)
      throw Error("cannot open HDF5 file '" + path.string() +
                  "' (corrupt or truncated?)");
    Handle root(H5Gopen2(file->id(), "/", H5P_DEFAULT), H5Gclose);
    if (root.id() < 0)
      throw Error("HDF5 file '" + path.string() + "' has no root group");
    return File(file,
                std::make_shared<const std::string>(path.string()),
                std::move(root),
                "/");
  }

  void
  File::require_format(const std::string &format, long long max_version) const
  {
    const std::string name = *file_name;
    if (!has_attribute("format") ||
        H5Aexists(handle->id(), "format_version") <= 0)
      throw Error("'" + name + "' is not a " + format +
                  " file (no format attributes)");
    const std::string found = string_attribute("format");
    if (found != format)
      throw Error("'" + name + "' is not a " + format + " file (it is a '" +
                  found + "')");
    const long long version = int_attribute("format_version");
    if (version < 1) // versions count from 1
      throw Error("'" + name + "' claims format version " +
                  std::to_string(version) + " of " + format +
                  ", which does not exist (versions count from 1): the file "
                  "is damaged");
    if (version > max_version)
      throw Error("'" + name + "' is a " + format + " file of version " +
                  std::to_string(version) + "; this build reads up to " +
                  std::to_string(max_version));
  }

  void
  File::close()
  {
    if (!target.empty())
      {
        if (H5Fflush(file_handle->id(), H5F_SCOPE_LOCAL) < 0)
          fail("cannot flush the file");
        const ssize_t size = H5Fget_file_image(file_handle->id(), nullptr, 0);
        std::string   image(size > 0 ? std::size_t(size) : 0, '\0');
        if (size <= 0 ||
            H5Fget_file_image(file_handle->id(), image.data(), image.size()) !=
              size)
          fail("cannot take the file's image");
        reseal_superblock(image);
        write_file(target, image); // OutputError: the environment's fault
        target.clear();
      }
    handle.reset();
    file_handle.reset();
  }
} // namespace cohflow::coupling::hdf5
