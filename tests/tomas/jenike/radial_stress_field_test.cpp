// Radial stress field, flow factor, mass-flow limit and Enstad's cross-check against the oracles
// of models.md section 2, plus the hard cases of issue 3.
#include "silo/tomas/radial_stress_field.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "silo/core/constants.hpp"
#include "silo/core/error.hpp"
#include "silo/tomas/enstad_flow_factor.hpp"
#include "silo/tomas/flow_factor.hpp"

namespace silo::tomas::jenike {
namespace {

constexpr auto kCone = HopperShape::kCone;
constexpr auto kWedge = HopperShape::kWedge;
double Rad(double deg) { return DegToRad(deg); }

TEST(RadialStressField, DefaultOptionsAreValid) {
  std::string msg;
  EXPECT_TRUE(RadialStressFieldOptions{}.IsValid(&msg)) << msg;
  RadialStressFieldOptions bad;
  bad.scan_points = 2;
  EXPECT_FALSE(bad.IsValid(&msg));
  EXPECT_NE(msg.find("scan_points = 2"), std::string::npos) << msg;
}

TEST(RadialStressField, WallStressAngleMatchesFormula) {
  // psi_w = 90 + (phi_x + asin(sin phi_x / sin phi_e))/2: (30, 19) gives 119.8137 deg; exact
  // arithmetic, so 1e-3 deg only covers the printed digits.
  EXPECT_NEAR(RadToDeg(WallStressAngle(Rad(30), Rad(19))), 119.8137, 1e-3);
  EXPECT_THROW(WallStressAngle(Rad(30), Rad(31)), InvalidParameters);
}

TEST(RadialStressField, ShotOutcomesBracketTheRoot) {
  // s(0) far below the root makes psi rise too fast, far above it makes psi fall to 90 deg: the
  // two ends of the scan must have opposite classifications or the shooting cannot bracket.
  const Shot low = IntegrateRadialStressField(kCone, Rad(30), Rad(27.5), 1e-3);
  const Shot high = IntegrateRadialStressField(kCone, Rad(30), Rad(27.5), 10.0);
  EXPECT_EQ(high.outcome, ShotOutcome::kPsiTooLow);
  ASSERT_EQ(low.outcome, ShotOutcome::kReachedWall);
  EXPECT_GT(low.psi_end, WallStressAngle(Rad(30), Rad(19)));
}

TEST(FlowFactor, ConeOraclesWithinFivePercent) {
  // models.md: (30, 19, 27.5) -> 1.85 by the ODE, 1.8 on Jenike's chart; (40, 16, 29.5) -> 1.53,
  // published 1.5. The issue asks for 5 % of the chart values (chart reading error).
  const auto a = ComputeFlowFactor(kCone, Rad(30), Rad(19), Rad(27.5));
  const auto b = ComputeFlowFactor(kCone, Rad(40), Rad(16), Rad(29.5));
  ASSERT_TRUE(a && b);
  EXPECT_NEAR(a->flow_factor, 1.8, 0.05 * 1.8);
  EXPECT_NEAR(b->flow_factor, 1.5, 0.05 * 1.5);
  // And the ODE values of models.md to 1 % (they came from an independent integration).
  EXPECT_NEAR(a->flow_factor, 1.85, 0.01 * 1.85);
  EXPECT_NEAR(b->flow_factor, 1.53, 0.01 * 1.53);
  RadialStressFieldOptions all;
  all.scan_all_roots = true;
  const auto census = ComputeFlowFactor(kCone, Rad(30), Rad(19), Rad(27.5), all);
  ASSERT_TRUE(census);
  EXPECT_EQ(census->field.genuine_roots, 1);       // unique below the mass-flow limit
  EXPECT_EQ(census->flow_factor, a->flow_factor);  // the early stop returns the same root
  EXPECT_NEAR(a->field.psi_wall, WallStressAngle(Rad(30), Rad(19)), 1e-7);
}

TEST(FlowFactor, RootIsTightlyConverged) {
  // Halving every tolerance must not move ff by more than 1e-6 relative: the default tolerances
  // (ODE 1e-10, root 1e-12) are far below what the oracles need.
  RadialStressFieldOptions fine;
  fine.relative_tolerance = 1e-12;
  fine.absolute_tolerance = 1e-14;
  fine.root_tolerance = 1e-14;
  fine.scan_points = 97;
  const auto a = ComputeFlowFactor(kCone, Rad(40), Rad(16), Rad(29.5));
  const auto b = ComputeFlowFactor(kCone, Rad(40), Rad(16), Rad(29.5), fine);
  ASSERT_TRUE(a && b);
  EXPECT_NEAR(a->flow_factor, b->flow_factor, 1e-6 * b->flow_factor);
}

struct LimitCase {
  double phi_e, phi_x, expected;
};

class MassFlowLimitOracle : public ::testing::TestWithParam<LimitCase> {};

TEST_P(MassFlowLimitOracle, MatchesPublishedAndClosedForm) {
  const auto c = GetParam();
  const auto limit = MassFlowLimit(kCone, Rad(c.phi_e), Rad(c.phi_x));
  ASSERT_TRUE(limit.bounded);
  // Issue 3: within 0.3 deg of the published limit (one decimal printed).
  EXPECT_NEAR(RadToDeg(limit.half_angle), c.expected, 0.3);
  // The field's end and the closed form are the same condition (phi_e >= 30 deg); 0.005 deg
  // allows for the s(0) -> 0+ probe at s(0) = 1e-3 instead of 0.
  const auto closed = MassFlowLimitClosedForm(Rad(c.phi_e), Rad(c.phi_x));
  ASSERT_TRUE(closed);
  EXPECT_NEAR(RadToDeg(limit.half_angle), RadToDeg(*closed), 0.005);
}

INSTANTIATE_TEST_SUITE_P(Oracles, MassFlowLimitOracle,
                         ::testing::Values(LimitCase{30, 19, 30.2}, LimitCase{40, 20, 27.0},
                                           LimitCase{50, 20, 26.1}));

TEST(MassFlowLimit, HalfAngleWithinHalfDegreeOfTheLimit) {
  // Hard case: 0.5 and 0.05 deg below the limit a field exists with a finite ff, 0.05 and 0.5 deg
  // above it none does; ff stays bounded (no blow-up as the limit is approached).
  for (const auto& [pe, px] : {std::pair{30.0, 19.0}, {40.0, 20.0}, {50.0, 20.0}}) {
    const double lim = MassFlowLimit(kCone, Rad(pe), Rad(px)).half_angle;
    for (double d : {-0.5, -0.05}) {
      const auto ff = ComputeFlowFactor(kCone, Rad(pe), Rad(px), lim + Rad(d));
      ASSERT_TRUE(ff) << pe << "," << px << " at limit" << d;
      EXPECT_TRUE(std::isfinite(ff->flow_factor));
      EXPECT_GT(ff->flow_factor, 1.0);
      EXPECT_LT(ff->flow_factor, 3.0);
    }
    for (double d : {0.05, 0.5})
      EXPECT_FALSE(ComputeFlowFactor(kCone, Rad(pe), Rad(px), lim + Rad(d))) << pe << " +" << d;
  }
}

TEST(FlowFactor, PhiEFromTwentyToSeventyNeverNaN) {
  // Hard case: phi_e 20..70 deg for several walls and half-angles: every call returns a finite
  // ff > 0 or "no field", never NaN, never throws.
  for (double pe = 20; pe <= 70; pe += 5)
    for (double px : {5.0, 15.0, 0.95 * pe})
      for (double th : {2.0, 10.0, 20.0, 30.0, 45.0})
        for (auto shape : {kCone, kWedge}) {
          std::optional<FlowFactorResult> ff;
          ASSERT_NO_THROW(ff = ComputeFlowFactor(shape, Rad(pe), Rad(px), Rad(th)))
              << pe << " " << px << " " << th;
          if (ff) {
            EXPECT_TRUE(std::isfinite(ff->flow_factor) && ff->flow_factor > 0);
          }
        }
}

TEST(FlowFactor, PhiXCloseToPhiE) {
  // Hard case: phi_x -> phi_e puts psi_w on the singular line and the mass-flow limit near 0.
  // (30, 29.9): closed form 2.279 deg; below it ff is finite, above it there is no field; phi_x =
  // phi_e exactly gives no field at any practical angle (limit 0); phi_x > phi_e is rejected.
  const auto lim = MassFlowLimit(kCone, Rad(30), Rad(29.9));
  EXPECT_NEAR(RadToDeg(lim.half_angle), RadToDeg(*MassFlowLimitClosedForm(Rad(30), Rad(29.9))),
              0.005);
  const auto ff = ComputeFlowFactor(kCone, Rad(30), Rad(29.9), Rad(1.5));
  ASSERT_TRUE(ff);
  EXPECT_TRUE(std::isfinite(ff->flow_factor));
  EXPECT_FALSE(ComputeFlowFactor(kCone, Rad(30), Rad(29.9), Rad(5)));
  EXPECT_FALSE(ComputeFlowFactor(kCone, Rad(40), Rad(40), Rad(10)));
  EXPECT_EQ(MassFlowLimit(kCone, Rad(40), Rad(40)).half_angle, 0.0);
  EXPECT_THROW(ComputeFlowFactor(kCone, Rad(40), Rad(41), Rad(10)), InvalidParameters);
}

TEST(FlowFactor, PlaneFlowTakesTheGenuineContinuousBranch) {
  // Hard case: plane flow's spurious roots. A shooting function that lets trajectories run into
  // the singular line (or wrap psi past 180 deg) jumps there, and a bracketing solver converges to
  // the jump. Here such trajectories are stopped and count as "psi too high", every refined root is
  // re-integrated and kept only if its residual vanishes (else counted in spurious_roots), and the
  // largest genuine s(0) is the branch continuous from small half-angles. Checks: a 4x denser and
  // 10x wider scan finds the same single genuine root (1e-9 relative on ff), the residual is below
  // 1e-7 rad, and ff(theta) has no jumps (< 10 % per degree; ff rises steeply but smoothly near 60
  // deg) along theta = 5..60 deg.
  RadialStressFieldOptions dense;
  dense.scan_points = 200;
  dense.s_axis_max = 1e3;
  dense.scan_all_roots = true;
  for (const auto& [pe, px] : {std::pair{30.0, 19.0}, {50.0, 20.0}, {60.0, 25.0}}) {
    double previous = 0;
    for (double th = 5; th <= 60; th += 1) {
      const auto ff = ComputeFlowFactor(kWedge, Rad(pe), Rad(px), Rad(th));
      const auto ref = ComputeFlowFactor(kWedge, Rad(pe), Rad(px), Rad(th), dense);
      ASSERT_TRUE(ff && ref) << pe << " " << px << " " << th;
      EXPECT_EQ(ref->field.genuine_roots, 1) << th;
      EXPECT_NEAR(ff->flow_factor, ref->flow_factor, 1e-9 * ref->flow_factor) << th;
      EXPECT_NEAR(ff->field.psi_wall, WallStressAngle(Rad(pe), Rad(px)), 1e-7);
      if (previous > 0) {
        EXPECT_NEAR(ff->flow_factor, previous, 0.10 * previous) << pe << " " << th;
      }
      previous = ff->flow_factor;
    }
  }
}

TEST(FlowFactor, ConeFieldIsUniqueBelowTheLimit) {
  // Below the mass-flow limit the cone field has exactly one genuine root (the second branch
  // from s(0) -> 0 only appears beyond the limit), in a dense scan.
  RadialStressFieldOptions dense;
  dense.scan_points = 200;
  dense.scan_all_roots = true;
  for (double th : {5.0, 15.0, 25.0, 30.0}) {
    const auto ff = ComputeFlowFactor(kCone, Rad(30), Rad(19), Rad(th), dense);
    ASSERT_TRUE(ff);
    EXPECT_EQ(ff->field.genuine_roots, 1) << th;
    EXPECT_EQ(ff->field.spurious_roots, 0) << th;
  }
}

TEST(EnstadFlowFactor, CrossCheckOfConeOracles) {
  // Enstad's approximation is a cross-check: within 10 % of the radial-field ff for the two cone
  // oracles (it sits a few per cent above at (30, 19, 27.5): 1.95 vs 1.85).
  for (const auto& [pe, px, th] : {std::tuple{30.0, 19.0, 27.5}, {40.0, 16.0, 29.5}}) {
    const double e = EnstadFlowFactor(kCone, Rad(pe), Rad(px), Rad(th));
    const double j = ComputeFlowFactor(kCone, Rad(pe), Rad(px), Rad(th))->flow_factor;
    EXPECT_NEAR(e, j, 0.10 * j) << pe;
  }
  EXPECT_THROW(EnstadFlowFactor(kCone, Rad(30), Rad(19), Rad(0)), InvalidParameters);
}

TEST(MassFlowLimit, FrictionlessWall) {
  // phi_x = 0 puts psi_w exactly on the 90 deg bound: the field must still be found, its limit is
  // the closed form's 90 - acos((1 - S)/(2 S))/2 (60 deg for phi_e = 30), and ff is continuous
  // with a slightly rough wall (phi_x = 0.1 deg changes ff by about 1 %).
  EXPECT_NEAR(RadToDeg(MassFlowLimit(kCone, Rad(30), 0.0).half_angle), 60.0, 0.005);
  const auto smooth = ComputeFlowFactor(kCone, Rad(30), 0.0, Rad(20));
  const auto rough = ComputeFlowFactor(kCone, Rad(30), Rad(0.1), Rad(20));
  ASSERT_TRUE(smooth && rough);
  EXPECT_NEAR(smooth->flow_factor, rough->flow_factor, 0.02 * rough->flow_factor);
  EXPECT_TRUE(ComputeFlowFactor(kWedge, Rad(30), 0.0, Rad(20)));
}

TEST(MassFlowLimit, ClosedFormUndefinedBelowAsinOneThird) {
  // (1 - S)/(2 S) > 1 for sin phi_e < 1/3: the closed form has no value (std::nullopt).
  EXPECT_FALSE(MassFlowLimitClosedForm(Rad(19), Rad(5)));
  EXPECT_TRUE(MassFlowLimitClosedForm(Rad(20), Rad(5)));
}

}  // namespace
}  // namespace silo::tomas::jenike
