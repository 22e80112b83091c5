#include "verb.h"

namespace cohflow::apps
{
  std::vector<std::unique_ptr<Verb>>
  make_verbs()
  {
    std::vector<std::unique_ptr<Verb>> verbs;
    return verbs;
  }
} // namespace cohflow::apps
