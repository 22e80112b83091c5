#include <coupling/output_directory.h>
#include <coupling/vtu.h>

#include <cstdio>
#include <sstream>

namespace cohflow::coupling
{
  namespace
  {
    // A DataArray element, one tuple of value_of(k, component) per line.
    template <typename T, typename Fn>
    void
    data_array(std::ostream      &out,
               const std::string &type,
               const std::string &name,
               unsigned int       components,
               std::size_t        n,
               Fn                 value_of)
    {
      out << "        <DataArray type=\"" << type << "\"";
      if (!name.empty())
        out << " Name=\"" << name << "\"";
      out << " NumberOfComponents=\"" << components << "\" format=\"ascii\">\n";
      for (std::size_t k = 0; k < n; ++k)
        {
          out << "         ";
          for (unsigned int c = 0; c < components; ++c)
            out << ' ' << T(value_of(k, c));
          out << '\n';
        }
      out << "        </DataArray>\n";
    }

    void
    header(std::ostream &out, const std::string &type)
    {
      out.precision(12);
      out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"" << type
          << "\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <" << type
          << ">\n";
    }

    void
    footer(std::ostream &out, const std::string &type)
    {
      out << "    </Piece>\n  </" << type << ">\n</VTKFile>\n";
    }

    std::string
    numbered(const std::string &stem, std::size_t index, const char *ext)
    {
      char text[64];
      std::snprintf(text, sizeof text, "%s_%05zu.%s", stem.c_str(), index, ext);
      return text;
    }
  } // namespace

  std::string
  particles_vtu(const dem::Snapshot &s)
  {
    const std::size_t  n = s.n_disks();
    std::ostringstream out;
    header(out, "UnstructuredGrid");
    out << "    <Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n
        << "\">\n      <Points>\n";
    data_array<double>(out, "Float64", "", 3, n, [&](std::size_t k, int c) {
      return c < 2 ? s.position[k][c] : 0.0;
    });
    out << "      </Points>\n      <Cells>\n";
    data_array<long long>(
      out, "Int64", "connectivity", 1, n, [](std::size_t k, int) { return k; });
    data_array<long long>(
      out, "Int64", "offsets", 1, n, [](std::size_t k, int) { return k + 1; });
    data_array<int>(out, "UInt8", "types", 1, n, [](std::size_t, int) {
      return 1; // VTK_VERTEX
    });
    out << "      </Cells>\n      <PointData Scalars=\"radius\" "
           "Vectors=\"velocity\">\n";
    data_array<double>(out, "Float64", "radius", 1, n, [&](std::size_t k, int) {
      return s.radius[k];
    });
    data_array<double>(
      out, "Float64", "velocity", 3, n, [&](std::size_t k, int c) {
        return c < 2 ? s.velocity[k][c] : 0.0;
      });
    data_array<double>(out, "Float64", "omega", 1, n, [&](std::size_t k, int) {
      return s.omega[k];
    });
    data_array<int>(out, "UInt8", "wall", 1, n, [&](std::size_t k, int) {
      return int(s.is_wall[k]);
    });
    out << "      </PointData>\n";
    footer(out, "UnstructuredGrid");
    return out.str();
  }

  std::string
  contacts_vtp(const dem::Snapshot &s)
  {
    const std::size_t  n = s.contacts.size();
    std::ostringstream out;
    header(out, "PolyData");
    out << "    <Piece NumberOfPoints=\"" << 2 * n
        << "\" NumberOfVerts=\"0\" NumberOfLines=\"" << n
        << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n      <Points>\n";
    data_array<double>(out, "Float64", "", 3, 2 * n, [&](std::size_t k, int c) {
      const auto           &contact = s.contacts[k / 2];
      const Eigen::Vector2d a       = s.position[contact.i];
      const Eigen::Vector2d p       = k % 2 ? a + contact.branch : a;
      return c < 2 ? p[c] : 0.0;
    });
    out << "      </Points>\n      <Lines>\n";
    data_array<long long>(out,
                          "Int64",
                          "connectivity",
                          1,
                          2 * n,
                          [](std::size_t k, int) { return k; });
    data_array<long long>(out,
                          "Int64",
                          "offsets",
                          1,
                          n,
                          [](std::size_t k, int) { return 2 * (k + 1); });
    out << "      </Lines>\n      <CellData Scalars=\"normal_force\">\n";
    data_array<double>(out,
                       "Float64",
                       "normal_force",
                       1,
                       n,
                       [&](std::size_t k, int) { return s.contacts[k].f_n; });
    data_array<double>(out,
                       "Float64",
                       "tangential_force",
                       1,
                       n,
                       [&](std::size_t k, int) { return s.contacts[k].f_t; });
    out << "      </CellData>\n";
    footer(out, "PolyData");
    return out.str();
  }

  void
  PvdCollection::add(double time, const std::string &file)
  {
    entries.emplace_back(time, file);
  }

  std::string
  PvdCollection::text() const
  {
    std::ostringstream out;
    out.precision(12);
    out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" "
           "version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n";
    for (const auto &[time, file] : entries)
      out << "    <DataSet timestep=\"" << time
          << "\" group=\"\" part=\"0\" file=\"" << file << "\"/>\n";
    out << "  </Collection>\n</VTKFile>\n";
    return out.str();
  }

  std::pair<std::string, std::string>
  snapshot_file_names(std::size_t index)
  {
    return {numbered("particles", index, "vtu"),
            numbered("contacts", index, "vtp")};
  }

  std::pair<std::string, std::string>
  write_snapshot_files(const std::filesystem::path &dir,
                       const dem::Snapshot         &snapshot,
                       std::size_t                  index)
  {
    const auto [particles, contacts] = snapshot_file_names(index);
    write_text_atomically(dir / particles, particles_vtu(snapshot));
    write_text_atomically(dir / contacts, contacts_vtp(snapshot));
    return {particles, contacts};
  }
} // namespace cohflow::coupling
