// libFuzzer target: the rheology-table reader (coupling::read_table) on
// arbitrary bytes. A damaged table must be refused with a TableError (or
// the HDF5 layer's error, also a std::runtime_error), never crash, hang or
// end in any other exception. The seed corpus (corpus/table/) holds the
// shipped tables; tests/fuzz/README.md says how to run it.

#include <coupling/rheology_table.h>

#include <cstdint>
#include <string>

#include "input_file.h"

extern "C" int
LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
  const std::string &file = cohflow::fuzz::input_file(data, size, ".h5");
  try
    {
      const auto table = cohflow::coupling::read_table(file);
      (void)cohflow::coupling::table_info(table);
    }
  catch (const std::runtime_error &)
    {
      // refused: what a damaged file must get
    }
  return 0;
}
