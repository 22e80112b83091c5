// libFuzzer target: a parameter file of `cohflow calibrate` (the shear
// cell's subsections and the campaign's, the largest set of checks) read
// from arbitrary text. A bad file must be refused with a located
// ParameterFileError (or a ParameterError of the checks after parsing);
// any other exception, a crash or a hang is a finding. The seed corpus
// (corpus/parameters/) holds the shipped scenes; tests/fuzz/README.md says
// how to run it.

#include "parameter_file.h"

#include <deal.II/base/parameter_handler.h>

#include <cstdint>
#include <string>

#include "calibrate_parameters.h"
#include "input_file.h"

extern "C" int
LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
  using namespace cohflow::apps;
  const std::string       &file = cohflow::fuzz::input_file(data, size, ".prm");
  dealii::ParameterHandler prm;
  CalibrateParameters::declare_parameters(prm);
  CalibrateParameters parameters;
  try
    {
      parse_parameter_file(prm, file);
      parameters.parse_parameters(prm);
    }
  catch (const ParameterFileError &)
    {}
  catch (const ParameterError &)
    {}
  return 0;
}
