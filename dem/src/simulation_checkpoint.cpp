// Checkpoints of a DEM run (Simulation::SaveState, RestoreState; simulation.hpp): the whole
// solver state in the binary container of silo/core/checkpoint_file.hpp, so that a resumed run
// continues bitwise as the uninterrupted one for the same thread count (tests/hopper/
// restart_test.sh kills a run with SIGKILL). A state read from disk is checked entry by entry
// (StateCheck) before any of it is used: a corrupt or foreign file is refused with the section and
// the rule it breaks, and the simulation is left as it was.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "silo/core/error.hpp"
#include "silo/dem/simulation.hpp"

namespace silo::dem {

namespace {
std::vector<double*> DoubleArrays(Particles& p) {
  return {p.x.data(),      p.y.data(),    p.z.data(),        p.vx.data(),         p.vy.data(),
          p.vz.data(),     p.wx.data(),   p.wy.data(),       p.wz.data(),         p.fx.data(),
          p.fy.data(),     p.fz.data(),   p.tx.data(),       p.ty.data(),         p.tz.data(),
          p.radius.data(), p.mass.data(), p.inv_mass.data(), p.inv_inertia.data()};
}
constexpr int kDoubleArrays = 19;

void SaveList(CheckpointFile& f, const std::string& name, const ContactList& l,
              std::span<const std::uint32_t> keys) {
  f.PutU32(name + ".offset", l.offset);
  f.PutU32(name + ".partner", l.partner);
  f.PutU32(name + ".key", keys);
  f.PutDoubles(name + ".history", l.history);
}

const char* const kArrayNames[kDoubleArrays] = {
    "x",  "y",  "z",  "vx", "vy", "vz",     "wx",   "wy",       "wz",         "fx",
    "fy", "fz", "tx", "ty", "tz", "radius", "mass", "inv_mass", "inv_inertia"};

// Content checks of a state read from disk, before any of it is used: each rule one line naming
// the section, the entry and the rule (CheckpointError). Nothing here runs in a parallel region.
class StateCheck {
 public:
  explicit StateCheck(const CheckpointFile& f)
      : source_(f.source().empty() ? std::string("(in memory)") : f.source()) {}
  void That(bool ok, const std::string& section, const std::string& rule) const {
    if (!ok) throw CheckpointError(source_, section, ": " + rule);
  }
  /// Every element of `values` [begin, end) satisfies `ok`; else names the first that does not.
  template <class Values, class Pred>
  void Each(const Values& values, std::size_t begin, std::size_t end, const std::string& section,
            Pred ok, const std::string& rule) const {
    for (std::size_t i = begin; i < end; ++i)
      if (!ok(values[i]))
        throw CheckpointError(source_, section,
                              fmt::format(" [{}] = {}: {}", i - begin, values[i], rule));
  }
  template <class Values, class Pred>
  void Each(const Values& values, const std::string& section, Pred ok,
            const std::string& rule) const {
    Each(values, 0, values.size(), section, ok, rule);
  }

 private:
  std::string source_;
};

bool Finite(double v) { return std::isfinite(v); }

// A contact list in compressed-row form as Rebuild() leaves it: `owners` + 1 non-decreasing
// offsets from 0 to the entry count, partners below `partner_limit` (never the owner itself for
// pairs), each key the partner's persistent key, finite history.
ContactList RestoreList(const CheckpointFile& f, const StateCheck& check, const std::string& name,
                        int history_size, std::size_t owners, bool pairs,
                        const std::vector<std::uint32_t>& ids, std::size_t walls) {
  ContactList l;
  l.history_size = history_size;
  auto assign = [](auto& column, const auto& values) {
    column.assign(values.begin(), values.end());
  };
  assign(l.offset, f.U32(name + ".offset"));
  assign(l.partner, f.U32(name + ".partner"));
  assign(l.key, f.U32(name + ".key"));
  assign(l.history, f.Doubles(name + ".history"));
  check.That(
      l.offset.size() == owners + 1, name + ".offset",
      fmt::format("{} offsets for {} particles: must be particles + 1", l.offset.size(), owners));
  check.That(l.offset.front() == 0, name + ".offset",
             fmt::format("[0] = {}: must be 0", l.offset.front()));
  for (std::size_t i = 0; i + 1 < l.offset.size(); ++i)
    check.That(l.offset[i] <= l.offset[i + 1], name + ".offset",
               fmt::format("[{}] = {} > [{}] = {}: offsets must be non-decreasing", i, l.offset[i],
                           i + 1, l.offset[i + 1]));
  check.That(l.offset.back() == l.partner.size(), name + ".offset",
             fmt::format("last = {}: must equal the {} entries of {}.partner", l.offset.back(),
                         l.partner.size(), name));
  check.That(l.key.size() == l.partner.size(), name + ".key",
             fmt::format("{} keys for {} partners: must be equal", l.key.size(), l.partner.size()));
  check.That(l.history.size() == l.partner.size() * static_cast<std::size_t>(history_size),
             name + ".history",
             fmt::format("{} values for {} entries: must be {} per entry", l.history.size(),
                         l.partner.size(), history_size));
  const std::size_t limit = pairs ? owners : walls;
  check.Each(
      l.partner, name + ".partner", [&](std::uint32_t j) { return j < limit; },
      fmt::format("must be < {} ({})", limit, pairs ? "particles" : "walls"));
  for (std::size_t i = 0; i < owners; ++i)
    for (std::uint32_t e = l.offset[i]; e < l.offset[i + 1]; ++e) {
      const std::uint32_t j = l.partner[e];
      check.That(!pairs || j != i, name + ".partner",
                 fmt::format("[{}] = {}: a particle cannot touch itself", e, j));
      const std::uint32_t expected = pairs ? ids[j] : j;
      check.That(l.key[e] == expected, name + ".key",
                 fmt::format("[{}] = {}: must be the partner's {} {}", e, l.key[e],
                             pairs ? "id" : "wall index", expected));
    }
  check.Each(l.history, name + ".history", Finite, "must be finite");
  return l;
}
}  // namespace

namespace {
// The slots of the positional "dem.counters" and "dem.scalars" sections of a checkpoint, named
// once for SaveState and RestoreState (issue 15): the format is today's, so every checkpoint
// written before the names reads the same.
enum Counter : std::size_t {
  kCounterParticles,
  kCounterNextId,
  kCounterStep,
  kCounterRebuilds,
  kCounterSorts,
  kCounterRemoved,
  kCounterPairContacts,
  kCounterWallContacts,
  kCounterMaxOverlapParticle,
  kCounterHistorySize,
  kCounterMaterials,
  kCounterWalls,
  kCounters
};
enum Scalar : std::size_t {
  kScalarTime,
  kScalarRemovedMass,
  kScalarMaxOverlapFraction,
  kScalarSkin,
  kScalars
};
}  // namespace

void Simulation::SaveState(CheckpointFile& f) const {
  if (!initialized_) throw Error("Simulation::SaveState called before Initialize()");
  Particles& p = const_cast<Particles&>(particles_);  // read-only use of the array pointers
  const std::size_t n = p.size();
  std::vector<double> arrays;
  arrays.reserve(kDoubleArrays * n);
  for (double* a : DoubleArrays(p)) arrays.insert(arrays.end(), a, a + n);
  f.PutDoubles("dem.particles.arrays", arrays);
  f.PutU32("dem.particles.id", p.id);
  f.PutU32("dem.particles.material",
           std::vector<std::uint32_t>(p.material.begin(), p.material.end()));
  std::vector<std::uint64_t> counters(kCounters);
  counters[kCounterParticles] = n;
  counters[kCounterNextId] = p.next_id;
  counters[kCounterStep] = static_cast<std::uint64_t>(step_);
  counters[kCounterRebuilds] = static_cast<std::uint64_t>(stats_.rebuilds);
  counters[kCounterSorts] = static_cast<std::uint64_t>(stats_.sorts);
  counters[kCounterRemoved] = static_cast<std::uint64_t>(stats_.removed_particles);
  counters[kCounterPairContacts] = stats_.pair_contacts;
  counters[kCounterWallContacts] = stats_.wall_contacts;
  counters[kCounterMaxOverlapParticle] = stats_.max_overlap_particle;
  counters[kCounterHistorySize] = static_cast<std::uint64_t>(history_size_);
  counters[kCounterMaterials] = materials_.size();
  counters[kCounterWalls] = walls_.size();
  f.PutU64("dem.counters", counters);
  std::vector<double> scalars(kScalars);
  scalars[kScalarTime] = time_;
  scalars[kScalarRemovedMass] = stats_.removed_mass;
  scalars[kScalarMaxOverlapFraction] = stats_.max_overlap_fraction;
  scalars[kScalarSkin] = skin_;
  f.PutDoubles("dem.scalars", scalars);
  std::vector<double> xb;
  for (const auto* a : {&contacts_.xb, &contacts_.yb, &contacts_.zb})
    xb.insert(xb.end(), a->begin(), a->end());
  f.PutDoubles("dem.build_positions", xb);
  f.PutU32("dem.wall_flags", walls_.Flags());
  // Only a periodic run writes its box (a bounded run's checkpoint is unchanged), so a restore
  // into a setup with another box is refused.
  if (box_.Any())
    f.PutDoubles("dem.periodic", std::vector<double>{box_.lo[0], box_.length[0], box_.lo[1],
                                                     box_.length[1], box_.lo[2], box_.length[2]});
  // The format keeps the keys the lists drop between builds (partner ids, wall indices).
  SaveList(f, "dem.pairs", contacts_.pairs, ContactListBuilder::PairKeys(contacts_.pairs, p.id));
  SaveList(f, "dem.walls", contacts_.walls, contacts_.walls.partner);
}

void Simulation::RestoreState(const CheckpointFile& f) {
  if (!initialized_) throw Error("Simulation::RestoreState called before Initialize()");
  // Everything is read and checked first; the simulation changes only once all of it passed.
  const StateCheck check(f);
  const auto c = f.U64("dem.counters");
  check.That(c.size() == kCounters, "dem.counters",
             fmt::format("{} values: must be {}", c.size(), std::size_t(kCounters)));
  if (c[kCounterHistorySize] != static_cast<std::uint64_t>(history_size_) ||
      c[kCounterMaterials] != materials_.size() || c[kCounterWalls] != walls_.size())
    throw Error(
        "DEM checkpoint: written for a different contact model, material table or wall "
        "set");
  const std::vector<double> box =
      box_.Any() ? std::vector<double>{box_.lo[0],     box_.length[0], box_.lo[1],
                                       box_.length[1], box_.lo[2],     box_.length[2]}
                 : std::vector<double>{};
  if ((f.Has("dem.periodic") ? f.Doubles("dem.periodic") : std::vector<double>{}) != box)
    throw Error("DEM checkpoint: written for different periodic boundaries");
  constexpr std::uint64_t kMaxIndex = std::numeric_limits<std::int32_t>::max();
  constexpr std::uint64_t kMaxCount = std::numeric_limits<std::int64_t>::max();
  check.That(c[kCounterParticles] <= kMaxIndex, "dem.counters",
             fmt::format("particles = {}: must be < 2^31", c[kCounterParticles]));
  const std::size_t n = c[kCounterParticles];
  check.That(c[kCounterRemoved] <= kMaxIndex, "dem.counters",
             fmt::format("removed particles = {}: must be < 2^31", c[kCounterRemoved]));
  check.That(
      c[kCounterNextId] <= n + c[kCounterRemoved], "dem.counters",
      fmt::format("next id = {}: must be <= particles {} + removed {} (ids are handed out once)",
                  c[kCounterNextId], n, c[kCounterRemoved]));
  for (std::size_t k : {kCounterStep, kCounterRebuilds, kCounterSorts})
    check.That(c[k] <= kMaxCount, "dem.counters",
               fmt::format("[{}] = {}: must be < 2^63", k, c[k]));
  check.That(
      c[kCounterMaxOverlapParticle] <= std::numeric_limits<std::uint32_t>::max(), "dem.counters",
      fmt::format("max overlap particle = {}: must be a 32-bit id", c[kCounterMaxOverlapParticle]));
  const auto arrays = f.Doubles("dem.particles.arrays");
  const auto ids = f.U32("dem.particles.id");
  const auto mats = f.U32("dem.particles.material");
  const auto xb = f.Doubles("dem.build_positions");
  check.That(arrays.size() == kDoubleArrays * n, "dem.particles.arrays",
             fmt::format("{} values: must be {} x {} particles", arrays.size(), kDoubleArrays, n));
  check.That(ids.size() == n, "dem.particles.id",
             fmt::format("{} ids for {} particles", ids.size(), n));
  check.That(mats.size() == n, "dem.particles.material",
             fmt::format("{} materials for {} particles", mats.size(), n));
  check.That(xb.size() == 3 * n, "dem.build_positions",
             fmt::format("{} values: must be 3 x {} particles", xb.size(), n));
  const std::uint64_t next_id = c[kCounterNextId];
  check.Each(
      ids, "dem.particles.id", [&](std::uint32_t id) { return id < next_id; },
      fmt::format("must be < the next id {}", next_id));
  {
    std::vector<std::uint32_t> sorted = ids;
    std::sort(sorted.begin(), sorted.end());
    const auto dup = std::adjacent_find(sorted.begin(), sorted.end());
    check.That(
        dup == sorted.end(), "dem.particles.id",
        fmt::format("id {} appears twice: ids must be unique", dup == sorted.end() ? 0u : *dup));
  }
  check.Each(
      mats, "dem.particles.material", [&](std::uint32_t m) { return m < materials_.size(); },
      fmt::format("must be < {} (materials in the table)", materials_.size()));
  for (int k = 0; k < kDoubleArrays; ++k) {
    const std::string section = std::string("dem.particles.arrays.") + kArrayNames[k];
    const std::size_t b = k * n, e = (k + 1) * n;
    if (k < 15)
      check.Each(arrays, b, e, section, Finite, "must be finite");
    else
      check.Each(
          arrays, b, e, section, [](double v) { return std::isfinite(v) && v > 0; },
          "must be finite and > 0");
  }
  check.Each(xb, "dem.build_positions", Finite, "must be finite");
  const auto sc = f.Doubles("dem.scalars");
  check.That(sc.size() == kScalars, "dem.scalars",
             fmt::format("{} values: must be {}", sc.size(), std::size_t(kScalars)));
  check.That(std::isfinite(sc[kScalarTime]) && sc[kScalarTime] >= 0, "dem.scalars",
             fmt::format("time = {}: must be finite and >= 0", sc[kScalarTime]));
  check.That(std::isfinite(sc[kScalarRemovedMass]) && sc[kScalarRemovedMass] >= 0, "dem.scalars",
             fmt::format("removed mass = {}: must be finite and >= 0", sc[kScalarRemovedMass]));
  check.That(std::isfinite(sc[kScalarMaxOverlapFraction]) && sc[kScalarMaxOverlapFraction] >= 0,
             "dem.scalars",
             fmt::format("max overlap fraction = {}: must be finite and >= 0",
                         sc[kScalarMaxOverlapFraction]));
  check.That(std::isfinite(sc[kScalarSkin]) && sc[kScalarSkin] >= 0, "dem.scalars",
             fmt::format("skin = {}: must be finite and >= 0", sc[kScalarSkin]));
  const auto flags = f.U32("dem.wall_flags");
  check.That(flags.size() == walls_.size(), "dem.wall_flags",
             fmt::format("{} flags for {} walls", flags.size(), walls_.size()));
  check.Each(
      flags, "dem.wall_flags", [](std::uint32_t v) { return v <= 7; },
      "must be <= 7 (3 flag bits)");
  ContactList pairs =
      RestoreList(f, check, "dem.pairs", history_size_, n, true, ids, walls_.size());
  ContactList wall_list =
      RestoreList(f, check, "dem.walls", history_size_, n, false, ids, walls_.size());

  Particles p;
  for (auto* a : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.fx, &p.fy, &p.fz,
                  &p.tx, &p.ty, &p.tz, &p.radius, &p.mass, &p.inv_mass, &p.inv_inertia})
    a->resize(n);
  const auto targets = DoubleArrays(p);
  for (int k = 0; k < kDoubleArrays; ++k)
    std::copy(arrays.begin() + static_cast<std::ptrdiff_t>(k * n),
              arrays.begin() + static_cast<std::ptrdiff_t>((k + 1) * n), targets[k]);
  p.id.assign(ids.begin(), ids.end());
  p.material.assign(mats.begin(), mats.end());
  p.next_id = static_cast<std::uint32_t>(c[kCounterNextId]);
  particles_ = std::move(p);
  step_ = static_cast<std::int64_t>(c[kCounterStep]);
  stats_.rebuilds = static_cast<std::int64_t>(c[kCounterRebuilds]);
  stats_.sorts = static_cast<std::int64_t>(c[kCounterSorts]);
  stats_.removed_particles = static_cast<std::int64_t>(c[kCounterRemoved]);
  stats_.pair_contacts = c[kCounterPairContacts];
  stats_.wall_contacts = c[kCounterWallContacts];
  stats_.max_overlap_particle = static_cast<std::uint32_t>(c[kCounterMaxOverlapParticle]);
  time_ = sc[kScalarTime];
  stats_.removed_mass = sc[kScalarRemovedMass];
  stats_.max_overlap_fraction = sc[kScalarMaxOverlapFraction];
  skin_ = sc[kScalarSkin];
  contacts_.xb.assign(xb.begin(), xb.begin() + static_cast<std::ptrdiff_t>(n));
  contacts_.yb.assign(xb.begin() + static_cast<std::ptrdiff_t>(n),
                      xb.begin() + static_cast<std::ptrdiff_t>(2 * n));
  contacts_.zb.assign(xb.begin() + static_cast<std::ptrdiff_t>(2 * n), xb.end());
  walls_.SetFlags(flags);
  contacts_.walls_revision = walls_.revision();  // the saved lists already match these walls
  contacts_.pairs = std::move(pairs);
  contacts_.walls = std::move(wall_list);
  contacts_.ReleaseKeys();  // checked above; rebuilt from the partners at the next build
  forces_->Prepare(Inputs());
  watchdog_.Remember(step_, time_, particles_);
}

}  // namespace silo::dem
