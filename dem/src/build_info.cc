#include <dem/build_info.h>

namespace cohflow::dem
{
  const char *
  engine_instruction_set()
  {
#ifdef COHFLOW_DEM_ARCH
    return COHFLOW_DEM_ARCH;
#else
    return "default";
#endif
  }
} // namespace cohflow::dem
