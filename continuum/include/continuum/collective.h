#pragma once

// Errors that every rank learns about: under mpirun a rank that stops on
// an error while the others wait for it in a collective operation hangs
// the run for ever. A step that can fail on some ranks only (a rank's
// writes) runs through all_ranks_or_none(), which makes it fail on all.

#include <mpi.h>

#include <functional>
#include <stdexcept>

namespace cohflow::continuum
{
  /// An error thrown on every rank of a communicator at once (by
  /// all_ranks_or_none()): every rank can stop normally, none is left
  /// waiting. Its message is the first failing rank's.
  class CollectiveError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// Runs @p step on this rank; collective over @p communicator: if @p step
  /// throws on any rank, throws CollectiveError with the message of the
  /// lowest failing rank on every rank.
  void
  all_ranks_or_none(const std::function<void()> &step,
                    MPI_Comm                     communicator = MPI_COMM_WORLD);
} // namespace cohflow::continuum
