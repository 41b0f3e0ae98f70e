// The CPU force backend; what it does and why: openmp_force_evaluator.hpp.
#include "silo/dem/openmp_force_evaluator.hpp"

#include <omp.h>

#include <algorithm>

#include "silo/dem/pair_batch.hpp"

namespace silo::dem {

namespace {
// Owner i's own sum (its pairs, walls and body forces) into its slot of the thread's buffer.
inline void AddOwner(double* f, const Vec3& force, const Vec3& torque) {
  f[0] += force.x;
  f[1] += force.y;
  f[2] += force.z;
  f[3] += torque.x;
  f[4] += torque.y;
  f[5] += torque.z;
}
}  // namespace

void OpenMpForceEvaluator::Configure(const ForceSettings& settings) {
  settings_ = settings;
  lanes_ = PairBatchLanes();
  VisitForceModel(settings_, [&]<class M, class Drag, bool kPeriodic>() {
    history_size_ = M::kHistorySize;
    forces_on_chunk_ = &OpenMpForceEvaluator::ForcesOnChunk<M, Drag, kPeriodic>;
  });
}

void OpenMpForceEvaluator::Prepare(const ForceInputs& in) {
  const ContactList& pairs = in.contacts.pairs;
  const int nt = settings_.threads;
  // One chunk of owners per thread, on that thread. Tried: 4 chunks per thread handed out
  // dynamically (deterministic too: a chunk's sums do not depend on its thread), so that a
  // thread slowed by another process would take fewer; on this 2-core machine two threads then
  // ran slower (bench packing, 20,000: 1.00e7-1.03e7 against 1.2e7 particle-steps/s), and no
  // faster with a competing process, so it was not kept.
  const int t = nt;
  const std::size_t n = in.particles.size();
  partition_.assign(static_cast<std::size_t>(t) + 1, n);
  partition_[0] = 0;
  // Balance owners by work: list entries plus one per particle (body forces, walls).
  const double total = static_cast<double>(pairs.entries() + n);
  std::size_t i = 0;
  for (int k = 1; k < t; ++k) {
    const double target = total * k / t;
    while (i < n && static_cast<double>(pairs.offset[i] + i) < target) ++i;
    partition_[k] = i;
  }
  // Each chunk gets a buffer over the indices its owners and their partners span (cell order
  // keeps partners near their owners), not over all n particles.
  window_.assign(static_cast<std::size_t>(t), 0);
  buffers_.resize(static_cast<std::size_t>(t));
  touched_.resize(static_cast<std::size_t>(t));
  for (int k = 0; k < t; ++k) {
    std::size_t lo = partition_[k], hi = partition_[k + 1];
    for (std::uint32_t e = pairs.offset[partition_[k]]; e < pairs.offset[partition_[k + 1]]; ++e) {
      lo = std::min<std::size_t>(lo, pairs.partner[e]);
      hi = std::max<std::size_t>(hi, pairs.partner[e] + std::size_t{1});
    }
    window_[k] = lo;
    std::vector<std::uint8_t>& touched = touched_[k];
    touched.assign((hi - lo + kReduceBlock - 1) / kReduceBlock, 0);
    if (partition_[k + 1] > partition_[k])  // the owners' blocks: each owner's F and T are written
      std::fill(touched.begin() + (partition_[k] - lo) / kReduceBlock,
                touched.begin() + (partition_[k + 1] - 1 - lo) / kReduceBlock + 1, 1);
    for (std::uint32_t e = pairs.offset[partition_[k]]; e < pairs.offset[partition_[k + 1]]; ++e)
      touched[(pairs.partner[e] - lo) / kReduceBlock] = 1;
    // Fresh zero pages of the window's exact size (no old capacity). Dense where nearly every
    // block is touched (one chunk, or particles not in strips): on huge pages then.
    const auto used = static_cast<std::size_t>(std::count(touched.begin(), touched.end(), 1));
    buffers_[k] = ZeroPages(6 * (hi - lo), 10 * used >= 9 * touched.size());
  }
  slots_.resize(static_cast<std::size_t>(t));
  // 128 contacts: the batch's 17 columns (18 kB) stay in L1 from the gather through the kernel
  // to the sums. At 512 (70 kB) they did not: callgrind, bench packing, 20,000 particles, 20
  // steps: L1 read misses 14.8e6 -> 8.3e6, write misses 7.5e6 -> 1.4e6, instructions +0.4 %.
  constexpr std::size_t kBatchContacts = 128;
  if (batches_.size() < static_cast<std::size_t>(nt))
    batches_.resize(static_cast<std::size_t>(nt), ForceBatch{PairBatch(kBatchContacts)});
  const Particles& p = in.particles;
  auto all_equal = [](const auto& v) {
    return std::all_of(v.begin(), v.end(), [&](const auto& x) { return x == v[0]; });
  };
  uniform_ = all_equal(p.material);
  // One radius and one mass (the paper's scenes): the kernel then reads neither per contact.
  monodisperse_ = all_equal(p.radius) && all_equal(p.mass);
  prefetch_ = settings_.prefetch == PrefetchPolicy::kAlways ||
              (settings_.prefetch == PrefetchPolicy::kAuto &&
               WorkingSet(n, pairs.entries(), history_size_) > kPrefetchWorkingSetBytes);
}

void OpenMpForceEvaluator::Compute(int t, const ForceInputs& in) {
  // One chunk per thread (Prepare), or, when the step runs on fewer threads than the chunks
  // (Simulation's adapt_threads), each thread its share of them in order. A chunk's sums go to
  // its own buffer and statistics slot, so the result does not depend on the count.
  const int chunks = static_cast<int>(partition_.size()) - 1;
  const int active = omp_get_num_threads();  // 1 outside a parallel region
  for (int c = chunks * t / active; c < chunks * (t + 1) / active; ++c)
    (this->*forces_on_chunk_)(c, t, in);
  if (active > 1) barrier_.Wait(active, settings_.barrier_spin);
}

void OpenMpForceEvaluator::Reduce(Particles& p, std::size_t begin, std::size_t end) {
  double* const out[6] = {p.fx.data(), p.fy.data(), p.fz.data(),
                          p.tx.data(), p.ty.data(), p.tz.data()};
  // F and T in chunk order: chunk 0's value, then + chunk 1's, ... Outside its window a chunk's
  // value is +0.0, and adding +0.0 to a sum that started at +0.0 changes no bit (such a sum is
  // never -0.0), so it is skipped. One chunk: F and T are its sums, bit for bit.
  for (std::size_t s = 0; s < window_.size(); ++s) {
    ZeroPages& buf = buffers_[s];
    const std::size_t lo = window_[s], w = buf.size() / 6;
    const std::size_t b = std::min(end, std::max(begin, lo)),
                      e = std::max(b, std::min(end, lo + w));
    double* __restrict in = buf.data();
    if (s == 0) {  // chunk 0 sets F and T: its value inside its window, +0.0 outside
      for (int c = 0; c < 6; ++c) {
        std::fill(out[c] + begin, out[c] + b, 0.0);
        std::fill(out[c] + e, out[c] + end, 0.0);
      }
    }
    const std::uint8_t* touched = touched_[s].data();
    for (std::size_t q0 = b; q0 < e;) {
      const std::size_t block = (q0 - lo) / kReduceBlock;
      const std::size_t q1 = std::min(e, lo + (block + 1) * kReduceBlock);
      if (touched[block]) {
        for (std::size_t q = q0; q < q1; ++q) {
          double* f = in + 6 * (q - lo);
          for (int c = 0; c < 6; ++c) out[c][q] = s == 0 ? f[c] : out[c][q] + f[c];
          for (int c = 0; c < 6; ++c) f[c] = 0.0;  // zero again for the next step
        }
      } else if (s == 0) {  // +0.0, as the buffer holds there
        for (int c = 0; c < 6; ++c) std::fill(out[c] + q0, out[c] + q1, 0.0);
      }
      q0 = q1;
    }
  }
}

ForceStatistics OpenMpForceEvaluator::Statistics() const {
  ForceStatistics stats;
  stats.prefetching = prefetch_;
  for (std::size_t c = 0; c + 1 < partition_.size(); ++c) {
    const ChunkSlot& s = slots_[c];
    if (s.max_ratio > stats.max_overlap_fraction) {
      stats.max_overlap_fraction = s.max_ratio;
      stats.max_overlap_particle = s.max_id;
    }
    stats.pair_contacts += s.pairs;
    stats.wall_contacts += s.walls;
  }
  return stats;
}

std::size_t OpenMpForceEvaluator::MemoryBytes() const {
  std::size_t b =
      (partition_.capacity() + window_.capacity()) * 8 + slots_.capacity() * sizeof(ChunkSlot);
  for (std::size_t c = 0; c < buffers_.size(); ++c) {
    const ZeroPages& buf = buffers_[c];
    const std::vector<std::uint8_t>& touched = touched_[c];
    b += touched.capacity();
    if (buf.dense()) {
      b += buf.size() * 8;
      continue;
    }
    // Sparse: the small pages that the touched blocks overlap, each counted once.
    constexpr std::size_t kBlockBytes = kReduceBlock * 6 * 8;
    std::size_t pages = 0, last_page = static_cast<std::size_t>(-1);
    for (std::size_t block = 0; block < touched.size(); ++block) {
      if (!touched[block]) continue;
      const std::size_t first = block * kBlockBytes / kSmallPageBytes;
      const std::size_t end = std::min((block + 1) * kBlockBytes, buf.size() * 8);
      const std::size_t last = (end - 1) / kSmallPageBytes;
      pages += last - first + (first == last_page ? 0 : 1);
      last_page = last;
    }
    b += pages * kSmallPageBytes;
  }
  for (const auto& fb : batches_) b += fb.pairs.MemoryBytes();
  return b;
}

template <class M, class Drag, bool kPeriodic>
void OpenMpForceEvaluator::ForcesOnChunk(int chunk, int t, const ForceInputs& in) {
  Particles& p = in.particles;
  ContactList& pairs = in.contacts.pairs;
  ContactList& wall_list = in.contacts.walls;
  const MaterialTable& materials = in.materials;
  const double dt = settings_.time_step;
  const ContactSettings settings = settings_.contact;
  const FluidOptions fluid = settings_.fluid;
  const Vec3 g = settings_.gravity;
  const int hs = history_size_;
  const PeriodicBox box = settings_.box;
  constexpr bool kRolling = M::RollingModel::kEnabled;
  const std::size_t n_materials = materials.size();
  // One material for every particle (the usual case, uniform_ set at each build): the kernel
  // reads one parameter set.
  const PairParameters* params = uniform_ && p.size() > 0
                                     ? &materials.Pair(p.material[0], p.material[0])
                                     : &materials.Pair(0, 0);
  // The chunk adds into its buffer: F and T of particle q interleaved at 6 (q - lo), so that the
  // reaction on a partner touches one or two cache lines instead of six.
  double* const f6 = buffers_[chunk].data();
  const std::size_t lo = window_[chunk];
  double my_max = 0.0;
  std::uint32_t my_id = 0;
  std::size_t my_pairs = 0, my_walls = 0;
  ForceBatch& fb = batches_[t];
  PairBatch& batch = fb.pairs;
  batch.Clear();
  std::size_t first = partition_[chunk];  // first owner in the batch
  const PairBatchParticles view{p.vx.data(), p.vy.data(), p.vz.data(),     p.wx.data(),
                                p.wy.data(), p.wz.data(), p.radius.data(), p.mass.data()};

  // Evaluates the batch, then adds its contacts, the walls and the body forces of owners
  // [first, last) in list order: the same additions in the same order as one loop over
  // contacts, so the sums are bitwise those of the per-contact loop.
  auto flush = [&](std::size_t last) {
    const std::size_t count = batch.size();
    if constexpr (!kRolling) {
      // The touching contacts' tangential history into the batch; then the open contacts among
      // these owners' entries lose theirs (the write-back below stores the touching contacts'
      // new history). Where most entries touch (a packing), the gaps between touching entries
      // are few and short, and each is zeroed by a loop of its own. Where many do not (a flowing
      // hopper: about 40 % touch), the gaps' lengths are random and each loop's end was a
      // mispredicted branch per contact: the owners' whole entry range is zeroed at once
      // instead (24 B per entry, contiguous), which the write-back then overwrites at the
      // touching entries. Either way every open contact ends with none, bitwise as before
      // (flowing hopper, 20,000: 1.07x; docs/dem.md, tenth pass).
      const std::uint32_t* __restrict entry = batch.entry();
      double* __restrict c0 = batch.col(PairBatch::kH0);
      double* __restrict c1 = batch.col(PairBatch::kH1);
      double* __restrict c2 = batch.col(PairBatch::kH2);
      double* __restrict hist = pairs.history.data();
      const std::size_t e_first = pairs.offset[first], e_last = pairs.offset[last];
      const bool few_open = 4 * count >= 3 * (e_last - e_first);  // at most 1 in 4 entries
      std::size_t gap = e_first;                 // first entry not yet seen (few_open)
      auto reset_up_to = [&](std::size_t end) {  // open contacts [gap, end) lose their history
        for (; gap < end; ++gap) {
          hist[3 * gap] = 0.0;
          hist[3 * gap + 1] = 0.0;
          hist[3 * gap + 2] = 0.0;
        }
      };
      for (std::size_t q = 0; q < count; ++q) {
        const std::size_t e = entry[q];
        if (few_open) {
          reset_up_to(e);
          gap = e + 1;
        }
        const double* h = hist + e * 3;
        c0[q] = h[0];
        c1[q] = h[1];
        c2[q] = h[2];
      }
      if (few_open)
        reset_up_to(e_last);
      else
        std::fill(hist + 3 * e_first, hist + 3 * e_last, 0.0);
    }
    if constexpr (kRolling)
      EvaluatePairBatchScalar<M>(batch, view, params, uniform_, settings, dt, pairs.history.data(),
                                 hs);
    else {
      // Padded to the kernel's vector width (PairBatchLanes: 8, 4 or 2) with copies of the last
      // contact (scratch lanes): the vector loop then needs no scalar epilogue, which took ~4 %
      // of the AVX-512 kernel for the 0-7 contacts left of each batch (packing, 20,000: +5 %,
      // paired runs; docs/dem.md).
      batch.Resize(batch.PadTo(lanes_));
      EvaluatePairBatch(settings_.cohesion, uniform_, monodisperse_, batch, view, params, settings,
                        dt);
      batch.Resize(count);
    }
    const PairBatch::Index* b_owner = batch.owner();
    // The tangential history back into the list, in a pass of its own: the force loop below then
    // holds fewer pointers (they spilled to the stack when this was part of it).
    if constexpr (!kRolling) {
      static_assert(M::kHistorySize == 3, "the batch carries three history values");
      const double* __restrict h0 = batch.col(PairBatch::kH0);
      const double* __restrict h1 = batch.col(PairBatch::kH1);
      const double* __restrict h2 = batch.col(PairBatch::kH2);
      const std::uint32_t* __restrict entry = batch.entry();
      double* __restrict hist = pairs.history.data();
      for (std::size_t k = 0; k < count; ++k) {
        double* h = hist + static_cast<std::size_t>(entry[k]) * 3;
        h[0] = h0[k];
        h[1] = h1[k];
        h[2] = h2[k];
      }
    }
    // The watchdog's largest overlap ratio of the batch, first in list order; it enters the
    // running maximum at its owner, before that owner's walls, as it did contact by contact.
    // Four running maxima (a chain of one would serialise the loop), then the first contact
    // holding the maximum; max is exact and order-free, so this is the contact-by-contact result.
    const double* ratios = batch.col(PairBatch::kRatio);
    std::size_t k_max = count;
    {
      double m[4] = {my_max, my_max, my_max, my_max};
      std::size_t k = 0;
      for (; k + 4 <= count; k += 4)
        for (int u = 0; u < 4; ++u) m[u] = ratios[k + u] > m[u] ? ratios[k + u] : m[u];
      for (; k < count; ++k) m[0] = ratios[k] > m[0] ? ratios[k] : m[0];
      double batch_max = my_max;
      for (int u = 0; u < 4; ++u) batch_max = m[u] > batch_max ? m[u] : batch_max;
      if (batch_max > my_max)
        for (k_max = 0; ratios[k_max] != batch_max; ++k_max) {
        }
    }
    const std::size_t owner_max = k_max < count ? b_owner[k_max] : last;
    const double ratio_max = k_max < count ? ratios[k_max] : 0.0;
    my_pairs += count;
    const double* __restrict bfx = batch.col(PairBatch::kFx);
    const double* __restrict bfy = batch.col(PairBatch::kFy);
    const double* __restrict bfz = batch.col(PairBatch::kFz);
    const double* __restrict btix = batch.col(PairBatch::kTix);
    const double* __restrict btiy = batch.col(PairBatch::kTiy);
    const double* __restrict btiz = batch.col(PairBatch::kTiz);
    const double* __restrict btjx = batch.col(PairBatch::kTjx);
    const double* __restrict btjy = batch.col(PairBatch::kTjy);
    const double* __restrict btjz = batch.col(PairBatch::kTjz);
    const PairBatch::Index* __restrict partner = batch.partner();
    // Copies in locals of what the loop reads per owner: the wall call below is opaque, and
    // after it the compiler reloaded every captured reference for each owner (perf: the loads
    // of the wall offsets and of the window start took ~10 % of this lambda, packing 20,000).
    double* const f6_chunk = f6;
    const std::size_t lo_chunk = lo;
    const std::uint32_t* const wall_offset = wall_list.offset.data();
    const std::uint32_t* const owner_ends = batch.owner_end();
    const bool body_forces = Drag::kEnabled || fluid.buoyancy;
    std::size_t k = 0;
    // The owner's sums in six scalars, not in the Vec3s that the wall call takes by reference:
    // GCC kept those on the stack and read them back as pairs, a store-forwarding stall at every
    // owner (perf: ~10 % of this lambda, packing 20,000). Same additions in the same order.
    for (std::size_t i = first; i < last; ++i) {
      double sfx = 0.0, sfy = 0.0, sfz = 0.0, stx = 0.0, sty = 0.0, stz = 0.0;
      for (const std::size_t k_end = owner_ends[i - first]; k < k_end; ++k) {
        sfx += bfx[k];
        sfy += bfy[k];
        sfz += bfz[k];
        stx += btix[k];
        sty += btiy[k];
        stz += btiz[k];
        double* const fj = f6_chunk + 6 * (partner[k] - lo_chunk);
        fj[0] -= bfx[k];
        fj[1] -= bfy[k];
        fj[2] -= bfz[k];
        fj[3] += btjx[k];
        fj[4] += btjy[k];
        fj[5] += btjz[k];
      }
      if (i == owner_max && ratio_max > my_max) {
        my_max = ratio_max;
        my_id = p.id[i];
      }
      double* const fo = f6_chunk + 6 * (i - lo_chunk);
      if (wall_offset[i] == wall_offset[i + 1] && !body_forces) {
        AddOwner(fo, {sfx, sfy, sfz}, {stx, sty, stz});
        continue;
      }
      Vec3 fi{sfx, sfy, sfz}, ti{stx, sty, stz};
      const Vec3 xi{p.x[i], p.y[i], p.z[i]};
      const Vec3 vi{p.vx[i], p.vy[i], p.vz[i]};
      const Vec3 wi{p.wx[i], p.wy[i], p.wz[i]};
      const double ri = p.radius[i];
      my_walls += AddWallContacts<M>(in, i, xi, vi, wi, ri, p.mass[i], settings, dt, fi, ti,
                                     &my_max, &my_id);
      AddBodyForces<Drag>(vi, ri, fluid, g, fi);
      AddOwner(fo, fi, ti);
    }
    batch.Clear();
    first = last;
  };

  // Gathers the touching pairs of consecutive owners into the batch (their history, and the
  // reset of the open contacts', follow in flush()), flushing whenever the next owner might not
  // fit. Column pointers are held in locals, and the particle arrays are restrict (nothing writes
  // them here), so that the stores into the batch do not force reloads.
  double* col[PairBatch::kH2 + 1];
  auto bind = [&] {
    for (int c = 0; c <= PairBatch::kH2; ++c) col[c] = batch.col(static_cast<PairBatch::Column>(c));
  };
  bind();
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict z = p.z.data();
  const double* __restrict rad = p.radius.data();
  const std::uint16_t* __restrict mat = p.material.data();
  const std::uint32_t* __restrict partner = pairs.partner.data();
  double* __restrict hist = pairs.history.data();
  // Software prefetching (prefetch_, decided in Prepare). At 200,000 particles a step streams
  // ~80 MB, and the partners' columns, read at scattered indices about one cell plane apart, miss
  // the caches on their first touch each step. The partners of an owner lie in runs of
  // neighbouring cells, and its last partner (the highest index) lies on the leading edge, where
  // the lines are touched for the first time. So, per owner, the lines of the last partner of
  // the owner kOwnersAhead places on (its 11 columns and its force line) are prefetched. The
  // earlier scheme, the partner 48 entries ahead at every entry (12 instructions per entry,
  // mostly for lines already on their way), was slower: once per owner gained 4 % on the
  // bench hopper at 200,000 and kept the packing's figure (docs/dem.md, twelfth pass). The results
  // are bitwise unchanged: a prefetch only moves data.
  constexpr std::size_t kOwnersAhead = 8;  // 4, 8 and 16 measured alike
  const bool prefetch = prefetch_;
  const std::size_t owners_end = partition_[chunk + 1];
  const double* const ahead[] = {
      x,           y,           z,           rad,         p.vx.data(),  p.vy.data(),
      p.vz.data(), p.wx.data(), p.wy.data(), p.wz.data(), p.mass.data()};
  const bool one_kind = uniform_ && monodisperse_;
  std::size_t k = 0;  // filled slots of the batch
  for (std::size_t i = partition_[chunk]; i < owners_end; ++i) {
    const std::uint32_t e_begin = pairs.offset[i], e_end = pairs.offset[i + 1];
    if (k + (e_end - e_begin) > batch.capacity() || i - first == batch.capacity()) {
      batch.Resize(k);
      flush(i);
      k = 0;
      if (e_end - e_begin > batch.capacity()) {
        batch.Reserve(e_end - e_begin);
        bind();
      }
    }
    const double xi = x[i], yi = y[i], zi = z[i], ri = rad[i];
    const std::size_t pair_row = static_cast<std::size_t>(mat[i]) * n_materials;
    std::uint32_t* b_entry = batch.entry();
    PairBatch::Index* b_owner = batch.owner();
    PairBatch::Index* b_partner = batch.partner();
    PairBatch::Index* b_pair = batch.pair();
    std::uint32_t* b_owner_end = batch.owner_end();
    // The owner's history lines, which flush() reads about one batch later: the history (24 B
    // per entry) outgrows L2 already at 20,000 particles, and touched only at the touching
    // entries it is a stream with gaps that the hardware prefetcher follows poorly (packing,
    // 20,000: +4 %, 200,000: +5 %, hopper +1 %; paired runs, docs/dem.md).
    if constexpr (!kRolling) {
      const double* h_end = hist + std::size_t{3} * e_end;
      for (const double* h = hist + std::size_t{3} * e_begin; h < h_end; h += 8)
        __builtin_prefetch(h, 1);
      if (e_end > e_begin) __builtin_prefetch(h_end - 1, 1);
    }
    if (prefetch && i + kOwnersAhead < owners_end) {
      const std::uint32_t a_end = pairs.offset[i + kOwnersAhead + 1];
      if (a_end > pairs.offset[i + kOwnersAhead]) {
        const std::uint32_t ja = partner[a_end - 1];
        for (const double* column : ahead) __builtin_prefetch(column + ja);
        __builtin_prefetch(f6 + 6 * (ja - lo), 1);
      }
    }
    // One material and one radius (the paper's scenes, the bench): a partner's radius and material
    // are the owner's, so the loop reads neither (two of its partner streams; flowing hopper,
    // 20,000: +3.5 %, paired runs, docs/dem.md, twelfth pass).
    auto gather_entries = [&]<bool kOneKind>() {
      for (std::uint32_t e = e_begin; e < e_end; ++e) {
        const std::uint32_t j = partner[e];
        Vec3 d{xi - x[j], yi - y[j], zi - z[j]};
        if constexpr (kPeriodic) d = box.Image(d);
        const double r2 = Dot(d, d);
        const double rsum = kOneKind ? ri + ri : ri + rad[j];
        // Branch-free: every entry is written to slot k, and only a touching one advances k.
        // Whether a listed pair touches is unpredictable in a flowing hopper (about 40 % of the
        // entries within the skin do), and a branch on it, mispredicted, made this loop 44 % of the
        // hopper's time (perf, 20,000 particles). The history is read, and an open contact's
        // reset, in flush().
        const bool touching = r2 < rsum * rsum;
        col[PairBatch::kDx][k] = d.x;
        col[PairBatch::kDy][k] = d.y;
        col[PairBatch::kDz][k] = d.z;
        col[PairBatch::kR2][k] = r2;
        b_owner[k] = i;
        b_entry[k] = e;
        b_partner[k] = j;
        b_pair[k] = pair_row + (kOneKind ? mat[i] : mat[j]);
        if constexpr (kRolling) {  // the scalar kernel keeps its history in the list
          if (!touching)
            for (int c = 0; c < hs; ++c) hist[static_cast<std::size_t>(e) * hs + c] = 0.0;
        }
        k += touching;
      }
    };
    if (one_kind)
      gather_entries.template operator()<true>();
    else
      gather_entries.template operator()<false>();
    b_owner_end[i - first] = static_cast<std::uint32_t>(k);
  }
  batch.Resize(k);
  flush(owners_end);
  ChunkSlot& slot = slots_[chunk];
  slot.max_ratio = my_max;
  slot.max_id = my_id;
  slot.pairs = my_pairs;
  slot.walls = my_walls;
}

}  // namespace silo::dem
