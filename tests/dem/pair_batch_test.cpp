// The batched, vectorised pair kernel (pair_batch.hpp) against the scalar reference
// (MakePairContact + ContactModel::Evaluate): on random contacts covering sticking and sliding,
// new and loaded history, one and several material pairs, every cohesion model and both Coulomb
// bases, polydisperse and monodisperse (the kernel's variant that reads one radius and mass),
// forces, torques, overlap and the updated history must be bitwise equal. Exact equality is
// the contract (the same IEEE operations in the same order, no fused multiply-adds), so the
// batched force loop reproduces the per-contact loop's runs bit for bit on every instruction set.
#include "silo/dem/pair_batch.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <set>
#include <vector>

#include "dem_test_util.hpp"

namespace silo::dem {
namespace {

using testing::MakeMaterial;
using testing::MakePair;

MaterialTable TwoMaterials(double friction_scale = 1.0) {
  const double f = friction_scale;
  MaterialTable t;
  t.Add(MakeMaterial(5e7, 0.3, 2500), MakePair(0.85, 0.5 * f, 1e5));
  t.Add(MakeMaterial(2e8, 0.25, 1190), MakePair(0.5, 0.3 * f, 3e5));
  t.SetPair(0, 1, MakePair(0.7, 0.2 * f, 2e4));
  t.SetPair(1, 1, MakePair(0.3, 0.9 * f, 0.0));
  t.Finalize();
  return t;
}

template <class Cohesion>
void CheckExact(CohesionChoice choice, bool uniform, bool monodisperse,
                const ContactSettings& settings) {
  const MaterialTable table = TwoMaterials();
  const PairParameters* params = &table.Pair(0, 0);
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  constexpr std::size_t kCount = 1000;  // not a multiple of any vector width
  // Contact k joins particles 2k and 2k + 1.
  std::vector<double> v[8];  // vx vy vz wx wy wz radius mass
  for (auto& a : v) a.resize(2 * kCount);
  for (std::size_t q = 0; q < 2 * kCount; ++q) {
    for (int c = 0; c < 3; ++c) v[c][q] = 0.05 * u(rng);
    for (int c = 3; c < 6; ++c) v[c][q] = 25 * u(rng);
    v[6][q] = monodisperse ? 5e-4 : 5e-4 * (1.0 + 0.5 * u(rng));
    v[7][q] = monodisperse ? 1.3e-6 : 1e-6 * (1.5 + u(rng));
  }
  const PairBatchParticles view{v[0].data(), v[1].data(), v[2].data(), v[3].data(),
                                v[4].data(), v[5].data(), v[6].data(), v[7].data()};
  PairBatch batch(kCount);
  std::vector<double> history(3 * kCount);
  for (std::size_t k = 0; k < kCount; ++k) {
    const std::size_t s = batch.Push();
    const std::uint32_t i = static_cast<std::uint32_t>(2 * k), j = i + 1;
    const double r = (v[6][i] + v[6][j]) * (1.0 - 2e-3 * (1.0 + u(rng)));  // overlap <= 0.4 %
    Vec3 d{u(rng), u(rng), u(rng)};
    d *= r / Norm(d);
    // A third of the contacts new (they stick: |k_t v_t dt| < mu F_N), the others with a shear
    // of ~1e-6 m that exceeds the Coulomb limit, so both branches are exercised.
    const bool fresh = k % 3 == 0;
    const double values[PairBatch::kH2 + 1] = {d.x,
                                               d.y,
                                               d.z,
                                               Dot(d, d),
                                               fresh ? 0.0 : 2e-6 * u(rng),
                                               fresh ? 0.0 : 2e-6 * u(rng),
                                               fresh ? 0.0 : 2e-6 * u(rng)};
    for (int c = 0; c <= PairBatch::kH2; ++c)
      batch.col(static_cast<PairBatch::Column>(c))[s] = values[c];
    for (int c = 0; c < 3; ++c) history[3 * s + c] = values[PairBatch::kH0 + c];
    batch.entry()[s] = static_cast<std::uint32_t>(s);
    batch.owner()[s] = i;
    batch.partner()[s] = j;
    batch.pair()[s] = static_cast<std::uint32_t>(uniform ? 0 : k % 4);  // (0,0) (0,1) (1,0) (1,1)
  }
  auto copy = [&] {
    PairBatch c = batch;  // an empty batch of the same capacity
    for (std::size_t k = 0; k < kCount; ++k) {
      c.Push();
      for (int col = 0; col <= PairBatch::kH2; ++col)
        c.col(static_cast<PairBatch::Column>(col))[k] =
            batch.col(static_cast<PairBatch::Column>(col))[k];
      c.entry()[k] = batch.entry()[k];
      c.owner()[k] = batch.owner()[k];
      c.partner()[k] = batch.partner()[k];
      c.pair()[k] = batch.pair()[k];
    }
    return c;
  };
  PairBatch reference = copy(), sticking = copy(), padded = copy();
  EvaluatePairBatch(choice, uniform, monodisperse, batch, view, params, settings, 1e-6);
  EvaluatePairBatchScalar<ContactModel<Cohesion, NoRolling>>(reference, view, params, uniform,
                                                             settings, 1e-6, history.data(), 3);
  // With friction x 1e6 nothing slides: the contacts whose force differs are the sliding ones.
  const MaterialTable rough = TwoMaterials(1e6);
  EvaluatePairBatch(choice, uniform, monodisperse, sticking, view, &rough.Pair(0, 0), settings,
                    1e-6);
  std::size_t sliding = 0;
  for (std::size_t k = 0; k < kCount; ++k) {
    for (int c = PairBatch::kFx; c < PairBatch::kColumns; ++c)
      ASSERT_EQ(batch.col(static_cast<PairBatch::Column>(c))[k],
                reference.col(static_cast<PairBatch::Column>(c))[k])
          << "contact " << k << " column " << c;
    for (int c = 0; c < 3; ++c)
      ASSERT_EQ(batch.col(static_cast<PairBatch::Column>(PairBatch::kH0 + c))[k],
                history[3 * k + c])
          << "contact " << k << " history " << c;
    sliding += batch.col(PairBatch::kFx)[k] != sticking.col(PairBatch::kFx)[k] ? 1 : 0;
  }
  EXPECT_GT(sliding, kCount / 10);
  EXPECT_LT(sliding, kCount - kCount / 10);
  // Padding (PadTo, as the force loop pads to the vector width): the last real contact copied
  // into the scratch slots, the real contacts' results unchanged bit for bit.
  const std::size_t real = kCount - 3;
  padded.Resize(real);
  ASSERT_EQ(padded.PadTo(1), real);
  const std::size_t n = padded.PadTo(8);
  ASSERT_EQ(n % 8, 0u);
  ASSERT_GT(n, real);
  ASSERT_EQ(padded.size(), real);
  for (std::size_t q = real; q < n; ++q) {
    ASSERT_EQ(padded.partner()[q], padded.partner()[real - 1]);
    ASSERT_EQ(padded.col(PairBatch::kDx)[q], padded.col(PairBatch::kDx)[real - 1]);
  }
  padded.Resize(n);
  EvaluatePairBatch(choice, uniform, monodisperse, padded, view, params, settings, 1e-6);
  for (std::size_t k = 0; k < real; ++k)
    for (int c = PairBatch::kH0; c < PairBatch::kColumns; ++c)
      ASSERT_EQ(padded.col(static_cast<PairBatch::Column>(c))[k],
                batch.col(static_cast<PairBatch::Column>(c))[k])
          << "padded batch, contact " << k << " column " << c;
}

TEST(PairBatch, VectorisedKernelIsBitwiseTheScalarKernel) {
  for (bool uniform : {true, false}) {
    // mono: every particle of one radius and mass, the kernel's kMonodisperse variant.
    for (bool mono : {false, true}) {
      for (CoulombBasis basis : {CoulombBasis::kRepulsiveForce, CoulombBasis::kNetNormalForce}) {
        for (bool no_tension : {false, true}) {
          ContactSettings s;
          s.coulomb_basis = basis;
          s.no_tension = no_tension;
          CheckExact<NoCohesion>(CohesionChoice::kNone, uniform, mono, s);
          CheckExact<CohesionSjkr>(CohesionChoice::kSjkr, uniform, mono, s);
          CheckExact<CohesionSjkr2>(CohesionChoice::kSjkr2, uniform, mono, s);
        }
      }
    }
  }
}

// The layout the speed depends on (pair_batch.hpp, Reserve): entry k of the 17 columns and of the
// 5 index arrays lies on 22 different cache lines of a 4 KiB page, for the usual capacity and for
// the larger ones a batch grows to for an owner with many partners, whatever malloc returned.
TEST(PairBatch, ArraysLieAtDistinctPageOffsets) {
  for (std::size_t capacity : {128, 504, 1016, 4096}) {
    PairBatch b(capacity);
    std::set<std::uintptr_t> lines;
    auto add = [&](const void* a) {
      lines.insert((reinterpret_cast<std::uintptr_t>(a) % 4096) / 64);
    };
    for (int c = 0; c < PairBatch::kColumns; ++c) add(b.col(static_cast<PairBatch::Column>(c)));
    add(b.entry());
    add(b.owner());
    add(b.partner());
    add(b.pair());
    add(b.owner_end());
    EXPECT_EQ(lines.size(), std::size_t{PairBatch::kColumns + 5}) << "capacity " << capacity;
  }
}

}  // namespace
}  // namespace silo::dem
