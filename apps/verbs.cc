#include "verb.h"

namespace cohflow::apps
{
  // Each defined in its verb_<name>.cc.
  std::unique_ptr<Verb>
  make_flow_verb();
  std::unique_ptr<Verb>
  make_shear_verb();
  std::unique_ptr<Verb>
  make_calibrate_verb();
  std::unique_ptr<Verb>
  make_dem_flow_verb();
  std::unique_ptr<Verb>
  make_verify_verb();
  std::unique_ptr<Verb>
  make_bench_verb();

  std::vector<std::unique_ptr<Verb>>
  make_verbs()
  {
    std::vector<std::unique_ptr<Verb>> verbs;
    verbs.push_back(make_shear_verb());
    verbs.push_back(make_calibrate_verb());
    verbs.push_back(make_flow_verb());
    verbs.push_back(make_dem_flow_verb());
    verbs.push_back(make_verify_verb());
    verbs.push_back(make_bench_verb());
    return verbs;
  }
} // namespace cohflow::apps
