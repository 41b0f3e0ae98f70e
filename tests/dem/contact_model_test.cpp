// The parameterised suite every composition of contact sub-models passes, plus derivative checks
// of the elastic and cohesive parts against finite differences of their potentials.
#include "silo/dem/contact_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "dem_test_util.hpp"

namespace silo::dem {
namespace {

using testing::MakeMaterial;
using testing::MakePair;

struct Choice {
  CohesionChoice cohesion;
  RollingChoice rolling;
};

template <class M>
ContactResult EvaluateBetween(const Vec3& xi, const Vec3& xj, const Vec3& vi, const Vec3& vj,
                              const Vec3& wi, const Vec3& wj, double R_i, double R_j,
                              const PairParameters& p, double* history) {
  const Vec3 d = xi - xj;
  const double r = Norm(d);
  ContactGeometry g = MakePairContact(d, r, R_i, R_j, 1e-3 * R_i, 1e-3 * R_j);
  g.velocity_rel = vi - vj;
  g.omega_i = wi;
  g.omega_j = wj;
  return M::Evaluate(g, p, {}, 1e-6, history);
}

template <class M>
class ContactModelSuite : public ::testing::Test {};

using Models =
    ::testing::Types<ContactModel<NoCohesion, NoRolling>, ContactModel<CohesionSjkr, NoRolling>,
                     ContactModel<CohesionSjkr2, NoRolling>,
                     ContactModel<NoCohesion, RollingConstantTorque>,
                     ContactModel<CohesionSjkr, RollingConstantTorque>,
                     ContactModel<CohesionSjkr, RollingElasticPlastic>,
                     ContactModel<CohesionSjkr2, RollingElasticPlastic>>;
TYPED_TEST_SUITE(ContactModelSuite, Models);

PairParameters SuiteParameters() {
  MaterialTable t;
  PairProperties pp = MakePair(0.6, 0.4, 2e5);
  pp.rolling_friction = 0.1;
  t.Add(MakeMaterial(1e8, 0.3, 2000), pp);
  t.Finalize();
  return t.Pair(0, 0);
}

// Newton's third law and symmetry under swapping the bodies: evaluating (j, i) must give exactly
// the opposite force and the swapped torques (tolerance: round-off of a few operations, 1e-12).
TYPED_TEST(ContactModelSuite, SwapSymmetryAndThirdLaw) {
  const PairParameters p = SuiteParameters();
  const Vec3 xi{0, 0, 0}, xj{0.9e-3, 0.3e-3, -0.2e-3};
  const Vec3 vi{0.1, -0.05, 0.02}, vj{-0.03, 0.07, 0.01};
  const Vec3 wi{10, -4, 3}, wj{-2, 5, 7};
  const double Ri = 0.55e-3, Rj = 0.45e-3;
  double h1[TypeParam::kHistorySize] = {}, h2[TypeParam::kHistorySize] = {};
  for (int step = 0; step < 5; ++step) {  // a few steps so the history is non-trivial
    const auto a = EvaluateBetween<TypeParam>(xi, xj, vi, vj, wi, wj, Ri, Rj, p, h1);
    const auto b = EvaluateBetween<TypeParam>(xj, xi, vj, vi, wj, wi, Rj, Ri, p, h2);
    const double scale = Norm(a.force);
    ASSERT_GT(scale, 0.0);
    EXPECT_NEAR(Norm(a.force + b.force), 0.0, 1e-12 * scale);
    EXPECT_NEAR(Norm(a.torque_i - b.torque_j), 0.0, 1e-12 * scale * Ri);
    EXPECT_NEAR(Norm(a.torque_j - b.torque_i), 0.0, 1e-12 * scale * Ri);
    // Angular momentum balance: (x_i - x_j) x F + T_i + T_j = 0 (levers R - delta/2 sum to r).
    const Vec3 balance = Cross(xi - xj, a.force) + a.torque_i + a.torque_j;
    EXPECT_NEAR(Norm(balance), 0.0, 1e-12 * scale * Ri);
  }
}

Simulation TwoSpheres(const Choice& c, double gap, double speed, double e, double k) {
  MaterialTable t;
  PairProperties pp = MakePair(e, 0.4, k);
  pp.rolling_friction = 0.05;
  t.Add(MakeMaterial(1e8, 0.3, 2000), pp);
  SimulationOptions o = testing::NoGravity(2e-8);
  o.cohesion = c.cohesion;
  o.rolling = c.rolling;
  o.skin = 2.0 * gap;
  Simulation sim(std::move(t), o);
  const double R = 0.5e-3;
  sim.particles().Add({0, 0, 0}, R, 2000, 0, {speed, 0.01, 0}, {0, 0, 50});
  sim.particles().Add({2 * R + gap, 0, 0}, R, 2000, 0, {-speed, 0, 0}, {0, 0, -20});
  sim.Initialize();
  return sim;
}

class SimulationSuite : public ::testing::TestWithParam<Choice> {};

// No force without overlap: two spheres inside each other's skin but apart feel nothing (exact).
TEST_P(SimulationSuite, ZeroForceWithoutOverlap) {
  Simulation sim = TwoSpheres(GetParam(), 1e-5, 0.01, 0.6, 1e6);
  sim.Step(3);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(Norm(sim.particles().Force(i)), 0.0);
    EXPECT_EQ(Norm(sim.particles().Torque(i)), 0.0);
  }
}

// A head-on impact returns e of the normal relative velocity (Chung & Ooi test 3 shows the
// Hertz-Tsuji law meets e to 1e-3). With cohesion of k = 1e3 J/m^3 the attraction is below 1e-3 of
// the impact force and rolling torques do not change the normal motion: tolerance 1 % of e.
TEST_P(SimulationSuite, EnergyLossMatchesRestitution) {
  for (double e : {1.0, 0.7}) {
    Simulation sim = TwoSpheres(GetParam(), 1e-7, 0.2, e, 1e3);
    const double v0 = sim.particles().vx[0] - sim.particles().vx[1];
    testing::RunUntil(sim, 200000, [](const Simulation& s) {
      return s.step() > 10 && s.statistics().pair_contacts == 0 &&
             s.particles().vx[0] < s.particles().vx[1];
    });
    const double v1 = sim.particles().vx[1] - sim.particles().vx[0];
    EXPECT_NEAR(v1 / v0, e, 0.01 * e) << "e = " << e;
    // Linear momentum conserved exactly up to round-off.
    EXPECT_NEAR(sim.particles().LinearMomentum().x, 0.0, 1e-12 * sim.particles().mass[0] * v0);
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllModels, SimulationSuite,
    ::testing::Values(Choice{CohesionChoice::kNone, RollingChoice::kNone},
                      Choice{CohesionChoice::kSjkr, RollingChoice::kNone},
                      Choice{CohesionChoice::kSjkr2, RollingChoice::kNone},
                      Choice{CohesionChoice::kNone, RollingChoice::kConstantTorque},
                      Choice{CohesionChoice::kSjkr, RollingChoice::kElasticPlastic}));

// Elastic part: F = dU/d(delta) with U = 8/15 Y* sqrt(R*) delta^(5/2). Central differences with
// h = 1e-4 delta have truncation error ~(h/delta)^2 = 1e-8: tolerance 1e-7 relative.
TEST(ContactModel, ElasticForceIsDerivativeOfEnergy) {
  const double Y = 3e7, R = 2e-4;
  for (double delta : {1e-8, 1e-6, 1e-5}) {
    const double h = 1e-4 * delta;
    const double fd = (NormalHertzTsuji::ElasticEnergy(delta + h, R, Y) -
                       NormalHertzTsuji::ElasticEnergy(delta - h, R, Y)) /
                      (2 * h);
    const auto f = NormalHertzTsuji::Evaluate(delta, 0.0, R, 1.0, Y,
                                              TsujiDampingConstant(-0.1, 2.0 * Y), false);
    EXPECT_NEAR(f.elastic, fd, 1e-7 * f.elastic);
    EXPECT_DOUBLE_EQ(f.force, f.elastic);  // no velocity, no damping
  }
}

// sjkr's force k pi a^2 is k times the derivative of the lens volume V(delta) common to both
// spheres (dV/d(delta) is the intersection circle's area): an independent check of the
// geometry. Lens volume from the standard sphere-sphere intersection formula; central
// differences: tolerance 1e-6 relative.
TEST(ContactModel, SjkrForceIsCohesionEnergyDerivative) {
  const double Ri = 0.6e-3, Rj = 0.4e-3, k = 1e6;
  auto lens = [&](double delta) {
    const double r = Ri + Rj - delta;
    return kPi * delta * delta *
           (r * r + 2 * r * Rj - 3 * Rj * Rj + 2 * r * Ri + 6 * Ri * Rj - 3 * Ri * Ri) / (12 * r);
  };
  for (double delta : {1e-7, 1e-5, 1e-4}) {
    const double r = Ri + Rj - delta;
    const ContactGeometry g = MakePairContact({r, 0, 0}, r, Ri, Rj, 1, 1);
    const double h = 1e-4 * delta;
    const double fd = k * (lens(delta + h) - lens(delta - h)) / (2 * h);
    EXPECT_NEAR(CohesionSjkr::Force(g, k), fd, 1e-6 * fd);
    // sjkr2 doubles sjkr's first-order area 2 pi R* delta.
    const double first_order = 2 * kPi * g.radius_eff * g.overlap;
    EXPECT_NEAR(CohesionSjkr2::Area(g), 2 * first_order, 1e-12 * first_order);
    EXPECT_NEAR(CohesionSjkr::Area(g), first_order, 2 * g.overlap / (Ri + Rj) * first_order);
  }
}

// The Coulomb limit: a tangential displacement large enough to slide caps |F_t| at mu |F_N|,
// with F_N the repulsive (Hertz + damping) force by default (as LIGGGHTS 3.8) and the net force
// including cohesion on request. Exact algebra: tolerance 1e-12.
TEST(ContactModel, CoulombLimitAndItsBasis) {
  MaterialTable t;
  t.Add(MakeMaterial(1e8, 0.3, 2000), MakePair(0.9, 0.5, 5e6));
  t.Finalize();
  const PairParameters p = t.Pair(0, 0);
  const double R = 0.5e-3, delta = 1e-6, r = 2 * R - delta;
  ContactGeometry g = MakePairContact({r, 0, 0}, r, R, R, 1e-6, 1e-6);
  g.velocity_rel = {0, 1.0, 0};  // sliding fast
  using M = ContactModel<CohesionSjkr, NoRolling>;
  for (CoulombBasis basis : {CoulombBasis::kNetNormalForce, CoulombBasis::kRepulsiveForce}) {
    ContactSettings s;
    s.coulomb_basis = basis;
    double h[3] = {0, 0, 0};
    const auto res = M::Evaluate(g, p, s, 1e-5, h);
    const double elastic = 4.0 / 3.0 * p.youngs_eff * std::sqrt(g.radius_eff * delta) * delta;
    const double damping = res.normal_force + CohesionSjkr::Force(g, p.cohesion) - elastic;
    const double f_n = basis == CoulombBasis::kNetNormalForce ? std::abs(res.normal_force)
                                                              : std::abs(elastic + damping);
    const double f_t = std::hypot(res.force.y, res.force.z);
    EXPECT_NEAR(f_t, 0.5 * f_n, 1e-12 * f_n);
    EXPECT_LT(res.force.y, 0.0);  // opposes the sliding
  }
}

// The damping coefficients are computed as per-pair constants times one shared root q =
// sqrt(m* sqrt(R* delta)) (normal_hertz.hpp), and the sliding history as the shear times the
// Coulomb ratio: exact rewrites of LIGGGHTS 3.8's -2 sqrt(5/6) beta sqrt(S_n m*), sqrt(k_t m*)
// and -F_t/k_t. They differ from those forms only by rounding: each side is a chain of at most
// 8 correctly rounded operations, so the tolerance is 16 ulp (3.6e-15) of the compared term,
// over moduli, restitutions, sizes and overlaps spanning the scenes in use.
TEST(ContactModel, SharedDampingRootIsLiggghtsFormToRounding) {
  const double eps = std::numeric_limits<double>::epsilon();
  for (double youngs : {5e6, 5e7, 3e12})
    for (double e : {0.1, 0.5, 0.85, 0.99})
      for (double R : {1e-4, 0.5e-3, 5e-3})
        for (double frac : {1e-7, 1e-4, 1e-2}) {
          MaterialTable t;
          t.Add(MakeMaterial(youngs, 0.3, 2500), MakePair(e, 0.5, 0));
          t.Finalize();
          const PairParameters p = t.Pair(0, 0);
          const double mass = 2500 * 4.0 / 3.0 * kPi * R * R * R;
          const double R_eff = 0.5 * R, m_eff = 0.5 * mass, delta = frac * R;
          const double v_n = -0.3, sqrt_rd = std::sqrt(R_eff * delta);
          // LIGGGHTS 3.8 normal_model_hertz.h and tangential_model_history.h as written.
          const double s_n = 2.0 * p.youngs_eff * sqrt_rd;
          const double gamma_n = -2.0 * std::sqrt(5.0 / 6.0) * p.beta * std::sqrt(s_n * m_eff);
          const double k_t = 8.0 * p.shear_eff * sqrt_rd;
          const double gamma_t = -2.0 * std::sqrt(5.0 / 6.0) * p.beta * std::sqrt(k_t * m_eff);
          const auto n = NormalHertzTsuji::Evaluate(delta, v_n, R_eff, m_eff, p.youngs_eff,
                                                    p.damping_normal, false);
          const double liggghts_n = (4.0 / 3.0) * p.youngs_eff * sqrt_rd * delta - gamma_n * v_n;
          EXPECT_NEAR(n.force, liggghts_n, 16 * eps * (n.elastic + std::abs(gamma_n * v_n)));
          EXPECT_GT(std::abs(n.force - n.elastic), 1e-6 * n.elastic);  // damping is seen
          // Sticking: a fresh contact moving tangentially for one step, far below the limit.
          const Vec3 normal{1, 0, 0}, v_t{0, 1e-3, 0};
          const double dt = 1e-7;
          double shear[3] = {0, 0, 0};
          const Vec3 f =
              TangentialMindlinHistory::Evaluate(v_t, normal, sqrt_rd, n.damping_root, p.shear_eff,
                                                 p.damping_tangential, 0.5, 1e30, dt, shear);
          const double liggghts_y = -k_t * (v_t.y * dt) - gamma_t * v_t.y;
          EXPECT_NEAR(f.y, liggghts_y, 16 * eps * (k_t * v_t.y * dt + gamma_t * v_t.y));
          // Sliding: the history after the Coulomb cap, against -F_t / k_t.
          double slid[3] = {0, 1e-3 * R, 0};
          const Vec3 g = TangentialMindlinHistory::Evaluate(
              {0, 0, 0}, normal, sqrt_rd, n.damping_root, p.shear_eff, p.damping_tangential, 0.5,
              1e-3 * k_t * slid[1], dt, slid);
          EXPECT_NEAR(slid[1], -g.y / k_t, 16 * eps * std::abs(g.y / k_t));
          EXPECT_LT(std::abs(g.y), k_t * 1e-3 * R);  // it did slide
        }
}

}  // namespace
}  // namespace silo::dem
