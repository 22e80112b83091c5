#pragma once

// ParaView output of DEM snapshots, written directly as VTK XML (ASCII):
// the disks as a VTU point cloud (radius, velocity, omega, wall flag) and
// the contact network as a VTP of line segments centre to centre (normal
// and tangential force), with PVD collections that index them by time.

#include <dem/snapshot.h>

#include <filesystem>
#include <string>
#include <vector>

namespace cohflow::coupling
{
  /// VTU text of the disks of @p snapshot.
  std::string
  particles_vtu(const dem::Snapshot &snapshot);

  /// VTP text of the contacts: one line per contact from the centre of i
  /// along the branch vector (across the periodic boundary it leaves the
  /// cell, as the minimum image does).
  std::string
  contacts_vtp(const dem::Snapshot &snapshot);

  /// A PVD collection: data set files (relative to the .pvd) by time.
  class PvdCollection
  {
  public:
    void
    add(double time, const std::string &file);

    std::string
    text() const;

    std::size_t
    size() const
    {
      return entries.size();
    }

  private:
    std::vector<std::pair<double, std::string>> entries;
  };

  /// particles_<index>.vtu and contacts_<index>.vtp (5 digits).
  std::pair<std::string, std::string>
  snapshot_file_names(std::size_t index);

  /// Writes particles_<index>.vtu and contacts_<index>.vtp into @p dir
  /// (atomically) and returns their names.
  std::pair<std::string, std::string>
  write_snapshot_files(const std::filesystem::path &dir,
                       const dem::Snapshot         &snapshot,
                       std::size_t                  index);
} // namespace cohflow::coupling
