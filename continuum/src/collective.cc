#include <continuum/collective.h>

#include <string>

namespace cohflow::continuum
{
  void
  all_ranks_or_none(const std::function<void()> &step, MPI_Comm communicator)
  {
    std::string message;
    bool        failed = false;
    try
      {
        step();
      }
    catch (const std::exception &e)
      {
        failed  = true;
        message = e.what();
      }
    catch (...)
      {
        failed  = true;
        message = "unknown error";
      }
    int rank = 0, size = 1;
    MPI_Comm_rank(communicator, &rank);
    MPI_Comm_size(communicator, &size);
    int first = failed ? rank : size;
    MPI_Allreduce(MPI_IN_PLACE, &first, 1, MPI_INT, MPI_MIN, communicator);
    if (first == size)
      return;
    int length = int(message.size());
    MPI_Bcast(&length, 1, MPI_INT, first, communicator);
    message.resize(std::size_t(length));
    MPI_Bcast(message.data(), length, MPI_CHAR, first, communicator);
    throw CollectiveError(message);
  }
} // namespace cohflow::continuum
