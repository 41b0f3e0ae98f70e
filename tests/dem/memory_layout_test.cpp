// Where the DEM keeps its particles in memory: the strip order of wide cell grids
// (CellList::CellOrder, neighbor_list.hpp) and the huge-page columns (huge_page_allocator.hpp).
// Both change only where data lie, so a run sorted in strips is checked against the brute-force
// reference, and the columns against plain vectors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numeric>
#include <random>
#include <vector>

#include "dem_test_util.hpp"
#include "silo/dem/huge_page_allocator.hpp"
#include "silo/dem/neighbor_list.hpp"

namespace silo::dem {
namespace {

// One particle per node of an nx x ny x nz lattice of spacing h [m], in a shuffled order. Binned
// with cells of 0.999 h (CellSize), node (i, j, k) lies in cell (i, j, k), clear of the cells'
// faces, so the rounding of a division cannot move it.
Particles OnePerCell(int nx, int ny, int nz, double h) {
  std::vector<Vec3> points;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) points.push_back({(i + 0.5) * h, (j + 0.5) * h, (k + 0.5) * h});
  std::mt19937_64 rng(5);
  std::shuffle(points.begin(), points.end(), rng);
  Particles p;
  for (const Vec3& x : points) p.Add(x, 0.2 * h, 2500.0, 0);
  return p;
}

struct CellIndex {
  int x, y, z;
};
CellIndex CellOf(const Particles& p, std::size_t i, double h) {
  return {static_cast<int>(std::lround(p.x[i] / h - 0.5)),
          static_cast<int>(std::lround(p.y[i] / h - 0.5)),
          static_cast<int>(std::lround(p.z[i] / h - 0.5))};
}
double CellSize(double h) { return 0.999 * h; }

bool IsPermutation(std::vector<std::uint32_t> order, std::size_t n) {
  std::sort(order.begin(), order.end());
  std::vector<std::uint32_t> identity(n);
  std::iota(identity.begin(), identity.end(), 0u);
  return order == identity;
}

// A plane of 24 x 20 = 480 cells fits CellList::kStripCells: plain cell order, x fastest, then y,
// then z.
TEST(CellOrder, APlaneThatFitsIsPlainCellOrder) {
  const double h = 1e-3;
  const Particles p = OnePerCell(24, 20, 5, h);
  CellList cells;
  cells.Build(p, CellSize(h));
  EXPECT_FALSE(cells.OrderUsesStrips());
  const auto order = cells.CellOrder();
  ASSERT_TRUE(IsPermutation(order, p.size()));
  for (std::size_t k = 0; k < order.size(); ++k) {
    const CellIndex c = CellOf(p, order[k], h);
    EXPECT_EQ(static_cast<std::size_t>((c.z * 20 + c.y) * 24 + c.x), k);
  }
}

// A plane of 40 x 41 = 1640 cells does not fit: strips of whole y rows, each within kStripCells
// cells, all of one strip (every z) before the next, and within a strip cell order.
TEST(CellOrder, AWidePlaneIsCutIntoStripsOfWholeRows) {
  const double h = 1e-3;
  const int nx = 40, ny = 41, nz = 4;
  const Particles p = OnePerCell(nx, ny, nz, h);
  CellList cells;
  cells.Build(p, CellSize(h));
  ASSERT_TRUE(cells.OrderUsesStrips());
  const auto order = cells.CellOrder();
  ASSERT_TRUE(IsPermutation(order, p.size()));
  // The strips as runs of the order: a new one begins where z falls back to the bottom.
  std::vector<std::pair<int, int>> strips;  // [first row, last row] of each strip
  int last_z = -1;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const CellIndex c = CellOf(p, order[k], h);
    if (k == 0 || c.z < last_z) strips.push_back({c.y, c.y});
    if (k > 0) {
      const CellIndex b = CellOf(p, order[k - 1], h);
      const bool same_row = b.y == c.y && b.z == c.z;
      const bool next_row_in_plane = b.z == c.z && c.y == b.y + 1 && c.x == 0 && b.x == nx - 1;
      const bool next_plane = c.z == b.z + 1 && c.x == 0 && b.x == nx - 1;
      const bool next_strip = c.z == 0 && b.z == nz - 1 && c.y == b.y + 1 && c.x == 0;
      EXPECT_TRUE((same_row && c.x == b.x + 1) || next_row_in_plane || next_plane || next_strip)
          << "cell " << k << " (" << c.x << ", " << c.y << ", " << c.z << ") after (" << b.x << ", "
          << b.y << ", " << b.z << ")";
    }
    strips.back().second = std::max(strips.back().second, c.y);
    last_z = c.z;
  }
  // 768 / 40 = 19 rows at most; 41 rows then take 3 strips of 14, 14 and 13 rows.
  ASSERT_EQ(strips.size(), 3u);
  EXPECT_EQ(strips[0], std::make_pair(0, 13));
  EXPECT_EQ(strips[1], std::make_pair(14, 27));
  EXPECT_EQ(strips[2], std::make_pair(28, 40));
  for (const auto& [first, last] : strips)
    EXPECT_LE((last - first + 1) * nx, CellList::kStripCells);
}

// A wide bed (a plane of about 31 x 31 = 961 cells of the list) is sorted in strips at set-up and
// then every rebuild; its contacts and forces are those of the brute-force reference, on one thread
// and on two (whose chunks' force windows then span both strips, of which Reduce skips the blocks
// the chunk does not touch). Tolerance as in NeighborList.MatchesBruteForceReference: the summation
// order differs, 1e-9 of the largest force.
Simulation WideBed(ForceBackend backend, int threads = 1) {
  const Material m = testing::MakeMaterial(5e7, 0.3, 2500);
  MaterialTable t =
      testing::MakeTable(m, testing::MakeMaterial(7e7, 0.25, 7800),
                         testing::MakePair(0.6, 0.5, 3e5), testing::MakePair(0.5, 0.3, 1e5));
  SimulationOptions o;
  o.time_step = 2e-6;
  o.backend = backend;
  o.threads = threads;
  o.sort_interval = backend == ForceBackend::kBruteForce ? 0 : 1;
  o.skin = 0.2e-3;
  o.allow_initial_overlap = true;
  Simulation sim(std::move(t), o);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const double a = 0.78e-3;  // lattice spacing: slight overlaps of spheres of radius 0.4 mm
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 40; ++i)
        sim.particles().Add(
            {i * a + (k % 2) * 0.5 * a, j * a + (k % 2) * 0.5 * a, 0.41e-3 + k * 0.55e-3},
            0.4e-3 * (1.0 + 0.02 * u(rng)), 2500, 0, {0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng)});
  sim.walls().Add(PlaneWall{{0, 0, 0}, {0, 0, 1}, 1}, "floor");
  sim.Initialize();
  return sim;
}

TEST(CellOrder, AWideBedSortedInStripsMatchesBruteForce) {
  Simulation ref = WideBed(ForceBackend::kBruteForce);
  Simulation fast1 = WideBed(ForceBackend::kVerletList, 1);
  Simulation fast2 = WideBed(ForceBackend::kVerletList, 2);
  EXPECT_EQ(fast1.statistics().sorts, 1) << "a plane wider than kStripCells is sorted at set-up";
  EXPECT_EQ(ref.statistics().sorts, 0);
  for (int round = 0; round < 3; ++round) {
    if (round > 0)
      for (Simulation* s : {&ref, &fast1, &fast2}) s->Step(100);
    std::printf("[oracle] step %lld: %zu contacts\n", static_cast<long long>(ref.step()),
                ref.TouchingContacts().size());
    for (const Simulation* fast : {&fast1, &fast2}) {
      EXPECT_EQ(ref.TouchingContacts(), fast->TouchingContacts());
      double scale = 0.0;
      const double diff = testing::MaxForceDifference(ref, *fast, &scale);
      EXPECT_LT(diff, 1e-9 * scale)
          << "step " << ref.step() << ", " << fast->options().threads << " thread(s)";
    }
  }
  EXPECT_GT(fast1.statistics().sorts, 1);
  EXPECT_GT(ref.statistics().pair_contacts, 1000u);
}

// The narrow scenes keep their input order at set-up (no sort where the plane fits).
TEST(CellOrder, ANarrowSceneKeepsItsOrderAtSetUp) {
  const Material m = testing::MakeMaterial(5e7, 0.3, 2500);
  MaterialTable t =
      testing::MakeTable(m, m, testing::MakePair(0.6, 0.5), testing::MakePair(0.6, 0.5));
  SimulationOptions o;
  o.time_step = 2e-6;
  o.sort_interval = 1;
  Simulation sim(std::move(t), o);
  for (int i = 0; i < 50; ++i) sim.particles().Add({0.0, 0.0, (49 - i) * 1e-3}, 0.4e-3, 2500, 0);
  sim.Initialize();
  EXPECT_EQ(sim.statistics().sorts, 0);
  for (int i = 0; i < 50; ++i) EXPECT_EQ(sim.particles().id[i], static_cast<std::uint32_t>(i));
}

// In strips a chunk's force window spans the other strip; its buffer holds memory only for the
// blocks it touches (ZeroPages), so four threads need about the memory of one. Before, each of the
// four buffers spanned most of the particles: about 48 B per particle and thread more. The scene:
// a lattice of 30 x 30 x 10 spheres 0.95 mm apart, within the list's reach (d + skin = 1 mm) but
// not touching, whose plane of 29 x 29 cells needs strips.
TEST(CellOrder, ForceBuffersInStripsDoNotGrowWithThreads) {
  auto lattice = [](int threads) {
    const Material m = testing::MakeMaterial(5e7, 0.3, 2500);
    SimulationOptions o = testing::NoGravity(2e-6);
    o.threads = threads;
    o.skin = 0.2e-3;
    Simulation sim(
        testing::MakeTable(m, m, testing::MakePair(0.6, 0.5), testing::MakePair(0.6, 0.5)), o);
    for (int k = 0; k < 10; ++k)
      for (int j = 0; j < 30; ++j)
        for (int i = 0; i < 30; ++i)
          sim.particles().Add({i * 0.95e-3, j * 0.95e-3, k * 0.95e-3}, 0.4e-3, 2500, 0);
    sim.Initialize();
    return sim;
  };
  const Simulation one = lattice(1);
  const Simulation four = lattice(4);
  ASSERT_EQ(one.statistics().sorts, 1) << "the plane must need strips";
  const double n = static_cast<double>(one.particles().size());
  const double per_particle_one = static_cast<double>(one.MemoryBytes()) / n;
  const double per_particle_four = static_cast<double>(four.MemoryBytes()) / n;
  std::printf("[memory] %.0f particles in strips: %.0f B per particle on 1 thread, %.0f on 4\n", n,
              per_particle_one, per_particle_four);
  EXPECT_LT(per_particle_four, per_particle_one + 48.0);
}

// ZeroPages: zero, writable, movable; sparse or dense.
TEST(HugePageColumns, ZeroPagesAreZeroAndMovable) {
  for (const bool dense : {true, false}) {
    ZeroPages a(3 * kHugePageBytes / sizeof(double) + 5, dense);
    ASSERT_NE(a.data(), nullptr);
    EXPECT_EQ(a.dense(), dense);
    for (std::size_t i = 0; i < a.size(); i += 997) EXPECT_EQ(a.data()[i], 0.0);
    a.data()[a.size() - 1] = 2.5;
    ZeroPages b = std::move(a);
    EXPECT_EQ(a.data(), nullptr);
    EXPECT_EQ(b.data()[b.size() - 1], 2.5);
    ZeroPages c(10, dense);
    c = std::move(b);
    EXPECT_EQ(c.data()[c.size() - 1], 2.5);
  }
  ZeroPages empty(0, false);
  EXPECT_EQ(empty.data(), nullptr);
}

// Large columns lie on a mapping of their own, aligned to a huge page, and behave as vectors:
// growth across the threshold, copies, and values bitwise kept.
TEST(HugePageColumns, LargeColumnsAreAlignedAndKeepTheirValues) {
  Column<double> c;
  std::vector<double> plain;
  const std::size_t n = 3 * kHugePageThreshold / sizeof(double) + 17;
  for (std::size_t i = 0; i < n; ++i) {
    const double v = std::sin(static_cast<double>(i)) * 1e-3;
    c.push_back(v);
    plain.push_back(v);
  }
  EXPECT_GE(c.capacity() * sizeof(double), kHugePageThreshold);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(c.data()) % kHugePageBytes, 0u);
  ASSERT_EQ(c.size(), plain.size());
  EXPECT_TRUE(std::equal(c.begin(), c.end(), plain.begin()));
  Column<double> copy = c;
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(copy.data()) % kHugePageBytes, 0u);
  EXPECT_TRUE(copy == c);
  c.resize(10);
  c.shrink_to_fit();  // below the threshold: the usual allocator again
  EXPECT_EQ(c.size(), 10u);
  EXPECT_TRUE(std::equal(c.begin(), c.end(), plain.begin()));
  Column<std::uint16_t> small(100, 7);
  EXPECT_EQ(small[99], 7);
}

}  // namespace
}  // namespace silo::dem
