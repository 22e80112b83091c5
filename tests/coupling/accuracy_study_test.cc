#include <coupling/accuracy_study.h>

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

namespace
{
  using namespace cohflow::coupling;

  // A synthetic set whose front is known: (cost, error) pairs where 0, 2
  // and 4 beat the rest; 1 is beaten by 0 (dearer, worse), 3 by 2 (as dear,
  // worse), 5 is non-finite.
  TEST(ParetoFront, KeepsOnlyUnbeatenPointsInOrderOfCost)
  {
    const std::vector<double> cost  = {1, 2, 3, 3, 10, NAN};
    const std::vector<double> error = {0.5, 0.6, 0.1, 0.2, 0.01, 0.001};
    EXPECT_EQ(pareto_front(cost, error), (std::vector<std::size_t>{0, 2, 4}));
  }

  TEST(ParetoFront, DropsAPointThatCostsMoreForTheSameError)
  {
    EXPECT_EQ(pareto_front({1, 2}, {0.1, 0.1}), (std::vector<std::size_t>{0}));
    EXPECT_TRUE(pareto_front({}, {}).empty());
  }

  TEST(PointError, SeparatesBiasFromNoise)
  {
    // value 0.55 +- 0.03 against 0.50 +- 0.04: bias +10 %, noise 6 %,
    // reference noise 8 %, total sqrt(0.1^2 + 0.06^2); a bias within 2
    // sigma of both noises (0.2) is not resolved.
    const auto e = error_against({0.55, 0.03}, {0.50, 0.04});
    EXPECT_NEAR(e.bias, 0.1, 1e-12);
    EXPECT_NEAR(e.noise, 0.06, 1e-12);
    EXPECT_NEAR(e.reference_noise, 0.08, 1e-12);
    EXPECT_NEAR(e.total, std::hypot(0.1, 0.06), 1e-12);
    EXPECT_FALSE(e.resolved);
    EXPECT_TRUE(error_against({0.7, 0.01}, {0.5, 0.01}).resolved);
  }

  TEST(AccuracyStudy, ReferenceErrsByItsNoiseAndReportedErrorsAreTheirOwn)
  {
    AccuracyStudy study;
    study.quantities = {"q_over_p"};
    study.reference  = 0;
    study.points     = {{"reference", 100, {{0.5, 0.005}}},
                        {"h=2", 10, {{0.52, 0.01}}},
                        {"h=4", 5, {{0.6, 0.01}}}};
    const auto e     = study.errors(0);
    EXPECT_NEAR(e[0].total, 0.01, 1e-12);
    EXPECT_NEAR(e[2].bias, 0.2, 1e-12);

    const std::string csv = accuracy_csv(study);
    // All three on the front: each cheaper one errs more.
    std::istringstream lines(csv);
    int                on_front = 0;
    for (std::string line; std::getline(lines, line);)
      if (line.find(",yes,\"\"") != std::string::npos)
        ++on_front;
    EXPECT_EQ(on_front, 3);
    EXPECT_NE(csv.find("relative to the reference point 'reference'"),
              std::string::npos);

    study.reference = AccuracyStudy::reported;
    EXPECT_NEAR(study.errors(0)[1].total, 0.52, 1e-12);
  }
} // namespace

namespace
{
  TEST(AccuracyStudy, AFlaggedPointIsReportedButNeverOnTheFront)
  {
    AccuracyStudy study;
    study.quantities = {"q_over_p"};
    study.reference  = 0;
    // The banded setting is cheaper and closer than the other: it would
    // be on the front, but its q/p is not a homogeneous flow's.
    study.points          = {{"reference", 100, {{0.5, 0.005}}, ""},
                             {"Np=250", 1, {{0.501, 0.001}}, "shear band"},
                             {"h=4", 5, {{0.6, 0.01}}, ""}};
    const std::string csv = accuracy_csv(study);
    EXPECT_NE(csv.find("\"Np=250\",1,q_over_p,0.501,0.001,0.002,0.002,0.01,"),
              std::string::npos)
      << csv;
    EXPECT_NE(csv.find(",no,no,\"shear band\""), std::string::npos) << csv;
    EXPECT_NE(csv.find("\"h=4\",5,"), std::string::npos);
    std::istringstream lines(csv);
    int                on_front = 0;
    for (std::string line; std::getline(lines, line);)
      if (line.find(",yes,\"") != std::string::npos)
        ++on_front;
    EXPECT_EQ(on_front, 2); // h=4 and the reference
  }
} // namespace
