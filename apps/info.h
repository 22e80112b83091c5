#pragma once

#include <ostream>

namespace cohflow::apps
{
  /// Versions of cohflow and of every library it was built with.
  void
  print_info(std::ostream &out);
} // namespace cohflow::apps
