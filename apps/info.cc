#include <deal.II/base/config.h>

#include "info.h"

#include <deal.II/base/revision.h>

#include <petscversion.h>

#include <coupling/version.h>
#include <dem/build_info.h>

#include <H5public.h>
#include <Trilinos_version.h>
#include <mpi.h>
#include <p4est_base.h>

#include <string>

#include <Eigen/Core>

namespace cohflow::apps
{
  namespace
  {
    std::string
    mpi_library()
    {
      char version[MPI_MAX_LIBRARY_VERSION_STRING];
      int  length = 0;
      MPI_Get_library_version(version, &length);
      std::string text(version, length);
      return text.substr(0, text.find_first_of(",\n"));
    }
  } // namespace

  void
  print_info(std::ostream &out)
  {
    out << "cohflow    " << coupling::code_version() << " (git "
        << coupling::git_revision() << ", " << coupling::build_type()
        << " build)\n"
        << "deal.II    " << DEAL_II_PACKAGE_VERSION << "\n"
        << "PETSc      " << PETSC_VERSION_MAJOR << '.' << PETSC_VERSION_MINOR
        << '.' << PETSC_VERSION_SUBMINOR << "\n"
        << "Trilinos   " << TRILINOS_VERSION_STRING << "\n"
        << "p4est      " << P4EST_VERSION << "\n"
        << "HDF5       " << H5_VERS_MAJOR << '.' << H5_VERS_MINOR << '.'
        << H5_VERS_RELEASE
#ifdef H5_HAVE_PARALLEL
        << " (parallel)"
#endif
        << "\n"
        << "MPI        " << mpi_library() << " (MPI " << MPI_VERSION << '.'
        << MPI_SUBVERSION << ")\n"
        << "Eigen      " << EIGEN_WORLD_VERSION << '.' << EIGEN_MAJOR_VERSION
        << '.' << EIGEN_MINOR_VERSION << "\n"
        << "compiler   " << __VERSION__ << "\n"
        << "DEM engine " << dem::engine_instruction_set()
        << " instruction set (CMake COHFLOW_DEM_ARCH)\n";
  }
} // namespace cohflow::apps
