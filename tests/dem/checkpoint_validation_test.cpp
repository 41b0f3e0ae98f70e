// A checkpoint is input from disk: one with a valid checksum but wrong content (an index out of
// range, arrays of unequal length, a NaN time, ...) is refused by RestoreState with a
// CheckpointError naming the section, before any of it is used, and the simulation is left as
// it was. Each corruption class found by the bad-input campaign (issue 16) is one case; a
// deterministic mutation sweep over every section checks that nothing else crashes (run under
// ASan + UBSan in CI).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <random>

#include "dem_test_util.hpp"
#include "silo/core/error.hpp"

namespace silo::dem {
namespace {

using testing::MakeMaterial;
using testing::MakePair;

// 60 particles on a jittered lattice in a cone on a plug, 2 threads (the force loop runs in a
// parallel region), stepped until they touch each other and the walls.
Simulation SmallPacking() {
  MaterialTable t = testing::MakeTable(MakeMaterial(5e7, 0.3, 2500), MakeMaterial(7e7, 0.25, 7800),
                                       MakePair(0.6, 0.5, 3e5), MakePair(0.5, 0.3, 1e5));
  SimulationOptions o;
  o.time_step = 2e-6;
  o.threads = 2;
  o.skin = 0.2e-3;
  o.allow_initial_overlap = true;
  Simulation sim(std::move(t), o);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const double a = 0.8e-3;
  for (int k = 0; k < 5; ++k)
    for (int j = -1; j <= 1; ++j)
      for (int i = -1; i <= 2; ++i)
        sim.particles().Add({i * a - 0.4e-3, j * a, 0.42e-3 + k * a},
                            0.4e-3 * (1.0 + 0.02 * u(rng)), 2500, 0);
  ConeFrustumWall cone;
  cone.z_bottom = 0;
  cone.z_top = 10e-3;
  cone.r_bottom = 2.5e-3;
  cone.r_top = 2.5e-3 + 10e-3 * std::tan(0.3);
  cone.material = 1;
  sim.walls().Add(cone, "cone");
  sim.walls().Add(DiscWall{{0, 0, 0}, {0, 0, 1}, 4e-3, 0, true, true, 1}, "plug");
  sim.Initialize();
  sim.Step(200);
  return sim;
}

CheckpointFile Saved(const Simulation& sim) {
  CheckpointFile f;
  sim.SaveState(f);
  return f;
}

// Serialised and read back: the checksum is valid, only the content is wrong.
CheckpointFile RoundTrip(const CheckpointFile& f) {
  return CheckpointFile::Deserialize(f.Serialize(), "corrupt.bin");
}

struct Corruption {
  const char* name;
  const char* section;  // must appear in the message
  std::function<void(CheckpointFile&)> apply;
};

template <class T, class Get>
void Edit(CheckpointFile& f, const std::string& section, Get get,
          const std::function<void(std::vector<T>&)>& edit) {
  std::vector<T> v = (f.*get)(section);
  edit(v);
  if constexpr (std::is_same_v<T, double>)
    f.PutDoubles(section, v);
  else if constexpr (std::is_same_v<T, std::uint32_t>)
    f.PutU32(section, v);
  else
    f.PutU64(section, v);
}
void EditU32(CheckpointFile& f, const std::string& s,
             const std::function<void(std::vector<std::uint32_t>&)>& e) {
  Edit<std::uint32_t>(f, s, &CheckpointFile::U32, e);
}
void EditU64(CheckpointFile& f, const std::string& s,
             const std::function<void(std::vector<std::uint64_t>&)>& e) {
  Edit<std::uint64_t>(f, s, &CheckpointFile::U64, e);
}
void EditDoubles(CheckpointFile& f, const std::string& s,
                 const std::function<void(std::vector<double>&)>& e) {
  Edit<double>(f, s, &CheckpointFile::Doubles, e);
}

const double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<Corruption> Corruptions() {
  return {
      {"pair partner past the particles", "dem.pairs.partner",
       [](auto& f) { EditU32(f, "dem.pairs.partner", [](auto& v) { v.at(0) = 1000000; }); }},
      {"pair partner is the owner", "dem.pairs.partner",
       [](auto& f) {
         const auto off = f.U32("dem.pairs.offset");
         std::size_t owner = 0;
         while (off.at(owner) == off.at(owner + 1)) ++owner;
         EditU32(f, "dem.pairs.partner", [&](auto& v) { v.at(off[owner]) = std::uint32_t(owner); });
       }},
      {"pair offsets decreasing", "dem.pairs.offset",
       [](auto& f) { EditU32(f, "dem.pairs.offset", [](auto& v) { v.at(5) = v.back() + 3; }); }},
      {"pair offset[0] not 0", "dem.pairs.offset",
       [](auto& f) { EditU32(f, "dem.pairs.offset", [](auto& v) { v.at(0) = 1; }); }},
      {"pair key not the partner id", "dem.pairs.key",
       [](auto& f) { EditU32(f, "dem.pairs.key", [](auto& v) { v.at(0) += 1; }); }},
      {"pair history NaN", "dem.pairs.history",
       [](auto& f) { EditDoubles(f, "dem.pairs.history", [](auto& v) { v.at(0) = kNaN; }); }},
      {"wall partner past the walls", "dem.walls.partner",
       [](auto& f) { EditU32(f, "dem.walls.partner", [](auto& v) { v.at(0) = 7; }); }},
      {"wall offsets short", "dem.walls.offset",
       [](auto& f) { EditU32(f, "dem.walls.offset", [](auto& v) { v.pop_back(); }); }},
      {"wall list entry count", "dem.walls.offset",
       [](auto& f) { EditU32(f, "dem.walls.offset", [](auto& v) { v.back() += 1; }); }},
      {"id past next id", "dem.particles.id",
       [](auto& f) { EditU32(f, "dem.particles.id", [](auto& v) { v.at(3) = 4000000000u; }); }},
      {"duplicate id", "dem.particles.id",
       [](auto& f) { EditU32(f, "dem.particles.id", [](auto& v) { v.at(3) = v.at(4); }); }},
      {"material past the table", "dem.particles.material",
       [](auto& f) { EditU32(f, "dem.particles.material", [](auto& v) { v.at(2) = 9; }); }},
      {"ids shorter than the particles", "dem.particles.id",
       [](auto& f) { EditU32(f, "dem.particles.id", [](auto& v) { v.pop_back(); }); }},
      {"particle arrays short", "dem.particles.arrays",
       [](auto& f) { EditDoubles(f, "dem.particles.arrays", [](auto& v) { v.pop_back(); }); }},
      {"position NaN", "dem.particles.arrays.x",
       [](auto& f) { EditDoubles(f, "dem.particles.arrays", [](auto& v) { v.at(1) = kNaN; }); }},
      {"radius negative", "dem.particles.arrays.radius",
       [](auto& f) {
         const std::size_t n = f.U32("dem.particles.id").size();
         EditDoubles(f, "dem.particles.arrays", [&](auto& v) { v.at(15 * n) = -1e-3; });
       }},
      {"build positions infinite", "dem.build_positions",
       [](auto& f) { EditDoubles(f, "dem.build_positions", [](auto& v) { v.at(0) = INFINITY; }); }},
      {"time NaN", "dem.scalars",
       [](auto& f) { EditDoubles(f, "dem.scalars", [](auto& v) { v.at(0) = kNaN; }); }},
      {"time negative", "dem.scalars",
       [](auto& f) { EditDoubles(f, "dem.scalars", [](auto& v) { v.at(0) = -1; }); }},
      {"skin infinite", "dem.scalars",
       [](auto& f) { EditDoubles(f, "dem.scalars", [](auto& v) { v.at(3) = INFINITY; }); }},
      {"scalars short", "dem.scalars",
       [](auto& f) { EditDoubles(f, "dem.scalars", [](auto& v) { v.pop_back(); }); }},
      {"counters short", "dem.counters",
       [](auto& f) { EditU64(f, "dem.counters", [](auto& v) { v.pop_back(); }); }},
      {"particle count huge", "dem.counters",
       [](auto& f) { EditU64(f, "dem.counters", [](auto& v) { v.at(0) = 1ull << 40; }); }},
      {"next id huge", "dem.counters",
       [](auto& f) { EditU64(f, "dem.counters", [](auto& v) { v.at(1) = 4000000000ull; }); }},
      {"step past int64", "dem.counters",
       [](auto& f) { EditU64(f, "dem.counters", [](auto& v) { v.at(2) = ~0ull; }); }},
      {"wall flag bits", "dem.wall_flags",
       [](auto& f) { EditU32(f, "dem.wall_flags", [](auto& v) { v.at(0) = 99; }); }},
      {"wall flags short", "dem.wall_flags",
       [](auto& f) { EditU32(f, "dem.wall_flags", [](auto& v) { v.pop_back(); }); }},
  };
}

TEST(CheckpointValidation, EachCorruptionClassIsRefusedNamingItsSection) {
  Simulation source = SmallPacking();
  ASSERT_GT(source.statistics().pair_contacts, 0u);
  ASSERT_GT(source.statistics().wall_contacts, 0u);
  const CheckpointFile good = Saved(source);
  Simulation target = SmallPacking();
  for (const Corruption& c : Corruptions()) {
    CheckpointFile bad = good;
    c.apply(bad);
    const CheckpointFile file = RoundTrip(bad);
    const std::int64_t step = target.step();
    const double x0 = target.particles().x.at(0);
    try {
      target.RestoreState(file);
      ADD_FAILURE() << c.name << ": accepted";
    } catch (const CheckpointError& e) {
      EXPECT_NE(std::string(e.what()).find(c.section), std::string::npos)
          << c.name << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find("corrupt.bin"), std::string::npos) << e.what();
    }
    // Refused before anything changed: the target still runs from where it was.
    EXPECT_EQ(target.step(), step) << c.name;
    EXPECT_EQ(target.particles().x.at(0), x0) << c.name;
  }
  target.Step(10);
  // The untouched file still restores.
  EXPECT_NO_THROW(target.RestoreState(RoundTrip(good)));
  EXPECT_EQ(target.step(), source.step());
}

// Deterministic mutation sweep: random entries of every section set to random bits; each
// mutated state is refused with a typed error or, if accepted (a changed velocity is valid
// content), steps on without crashing (a StabilityError is a clean outcome).
TEST(CheckpointValidation, MutatedSectionsNeverCrash) {
  Simulation source = SmallPacking();
  const CheckpointFile good = Saved(source);
  const std::vector<std::string> u32 = {
      "dem.particles.id", "dem.particles.material", "dem.wall_flags",
      "dem.pairs.offset", "dem.pairs.partner",      "dem.pairs.key",
      "dem.walls.offset", "dem.walls.partner",      "dem.walls.key"};
  const std::vector<std::string> doubles = {"dem.particles.arrays", "dem.scalars",
                                            "dem.build_positions", "dem.pairs.history",
                                            "dem.walls.history"};
  std::mt19937_64 rng(16);
  int refused = 0, accepted = 0, unstable = 0;
  Simulation target = SmallPacking();
  for (int trial = 0; trial < 300; ++trial) {
    CheckpointFile bad = good;
    const bool ints = trial % 3 != 2;
    const int which = trial % 5 == 4 ? 2 : 1;  // entries changed
    if (ints) {
      const std::string& s = u32[rng() % u32.size()];
      EditU32(bad, s, [&](auto& v) {
        for (int k = 0; k < which && !v.empty(); ++k)
          v[rng() % v.size()] = std::uint32_t(rng() >> (rng() % 33));
      });
    } else {
      const std::string& s = doubles[rng() % doubles.size()];
      EditDoubles(bad, s, [&](auto& v) {
        for (int k = 0; k < which && !v.empty(); ++k) {
          const std::uint64_t bits = rng();
          double d;
          std::memcpy(&d, &bits, sizeof d);
          v[rng() % v.size()] = d;
        }
      });
    }
    try {
      target.RestoreState(RoundTrip(bad));
      ++accepted;
      try {
        target.Step(20);
      } catch (const StabilityError&) {
        ++unstable;
      }
    } catch (const CheckpointError&) {
      ++refused;
    } catch (const Error&) {
      ++refused;
    }
  }
  std::printf(
      "[fuzz] checkpoint mutations: %d refused, %d accepted (%d of them then unstable), 0 "
      "crashes\n",
      refused, accepted, unstable);
  EXPECT_GT(refused, 150);
}

}  // namespace
}  // namespace silo::dem
