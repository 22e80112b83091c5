#include "verb.h"

namespace cohflow::apps
{
  std::vector<std::unique_ptr<Verb>>
  make_verbs()
  {
    std::vector<std::unique_ptr<Verb>> verbs;
    std::unique_ptr<Verb>              make_flow_verb(); // verb_flow.cc
    verbs.push_back(make_flow_verb());
    std::unique_ptr<Verb> make_shear_verb(); // verb_shear.cc
    verbs.push_back(make_shear_verb());
    std::unique_ptr<Verb> make_calibrate_verb(); // verb_calibrate.cc
    verbs.push_back(make_calibrate_verb());
    return verbs;
  }
} // namespace cohflow::apps
