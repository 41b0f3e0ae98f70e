// Jenike's flowability classes (Jenike 1964; Schulze, Powders and Bulk Solids): each boundary of
// ffc = sigma_1 / sigma_c from both sides, the non-cohesive limit and the refused stresses.
#include "silo/tomas/flowability.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "silo/core/error.hpp"

namespace silo::tomas::jenike {
namespace {

struct Boundary {
  double ffc;         // the class boundary
  Flowability below;  // the class just below it
  Flowability at;     // the class at and above it
};

// sigma_c = 1 Pa, so that sigma_1 / sigma_c is sigma_1 itself, exactly: the next double below the
// boundary is still below it after the division.
TEST(Flowability, EachBoundaryFromBothSides) {
  const Boundary boundaries[] = {
      {1.0, Flowability::kNotFlowing, Flowability::kVeryCohesive},
      {2.0, Flowability::kVeryCohesive, Flowability::kCohesive},
      {4.0, Flowability::kCohesive, Flowability::kEasyFlowing},
      {10.0, Flowability::kEasyFlowing, Flowability::kFreeFlowing},
  };
  for (const Boundary& b : boundaries) {
    SCOPED_TRACE(b.ffc);
    EXPECT_EQ(ClassifyFlowability(std::nextafter(b.ffc, 0.0), 1.0), b.below);
    EXPECT_EQ(ClassifyFlowability(b.ffc, 1.0), b.at);
    EXPECT_EQ(ClassifyFlowability(std::nextafter(b.ffc, 100.0), 1.0), b.at);
  }
}

// Stresses as a shear test gives them: the ratio decides, not either stress alone.
TEST(Flowability, RatioOfMeasuredStresses) {
  EXPECT_EQ(ClassifyFlowability(66.0, 54.0), Flowability::kVeryCohesive);  // docs/shear_test.md k3
  EXPECT_EQ(ClassifyFlowability(50.0, 60.0), Flowability::kNotFlowing);
  EXPECT_EQ(ClassifyFlowability(3000.0, 1000.0), Flowability::kCohesive);
  EXPECT_EQ(ClassifyFlowability(6000.0, 1000.0), Flowability::kEasyFlowing);
  EXPECT_EQ(ClassifyFlowability(1e4, 10.0), Flowability::kFreeFlowing);
}

// No unconfined strength: ffc is infinite (LevelEvaluation::ffc writes 0 for it), free-flowing.
TEST(Flowability, NoUnconfinedStrengthIsFreeFlowing) {
  EXPECT_EQ(ClassifyFlowability(450.0, 0.0), Flowability::kFreeFlowing);
}

TEST(Flowability, RefusesStressesOutsideTheirRange) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double sigma_1 : {0.0, -1.0, inf, nan})
    EXPECT_THROW(ClassifyFlowability(sigma_1, 1.0), InvalidParameters) << sigma_1;
  for (double sigma_c : {-1.0, inf, nan})
    EXPECT_THROW(ClassifyFlowability(100.0, sigma_c), InvalidParameters) << sigma_c;
}

TEST(Flowability, NamesAndRangesAsTheSourcesWriteThem) {
  EXPECT_STREQ(FlowabilityName(Flowability::kNotFlowing), "not flowing");
  EXPECT_STREQ(FlowabilityName(Flowability::kVeryCohesive), "very cohesive");
  EXPECT_STREQ(FlowabilityName(Flowability::kCohesive), "cohesive");
  EXPECT_STREQ(FlowabilityName(Flowability::kEasyFlowing), "easy-flowing");
  EXPECT_STREQ(FlowabilityName(Flowability::kFreeFlowing), "free-flowing");
  EXPECT_EQ(FlowabilityWithRange(Flowability::kNotFlowing), "not flowing (ffc < 1)");
  EXPECT_EQ(FlowabilityWithRange(Flowability::kVeryCohesive), "very cohesive (1 <= ffc < 2)");
  EXPECT_EQ(FlowabilityWithRange(Flowability::kCohesive), "cohesive (2 <= ffc < 4)");
  EXPECT_EQ(FlowabilityWithRange(Flowability::kEasyFlowing), "easy-flowing (4 <= ffc < 10)");
  EXPECT_EQ(FlowabilityWithRange(Flowability::kFreeFlowing), "free-flowing (ffc >= 10)");
}

}  // namespace
}  // namespace silo::tomas::jenike
