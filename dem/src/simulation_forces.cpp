// The DEM force loop of Simulation (simulation.hpp). The owners are cut into one contiguous chunk
// per thread, balanced by list length at each list build. A chunk gathers the touching pairs of a
// run of its owners into its thread's PairBatch, evaluates them with the vectorised kernel
// (pair_batch.hpp) and adds the results owner by owner, in list order, with the walls and body
// forces of each owner, into its own buffer: F and T interleaved per particle, over only the
// indices its owners and their partners reach (its window: about n / threads plus a slab of
// neighbours, not n). ReduceForces() sums the buffers in chunk order into the particle arrays and
// zeroes them for the next step. For a given thread count the same values are summed in the same
// order: a run is bitwise reproducible, and bitwise the per-contact loop with one force array per
// thread summed in thread order (the code before the batches).
#include <omp.h>

#include <algorithm>

#include "silo/dem/pair_batch.hpp"
#include "silo/dem/simulation.hpp"

namespace silo::dem {

namespace {
template <class Cohesion, class Rolling>
using Model = ContactModel<Cohesion, Rolling>;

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

void Simulation::PickForceKernel() {
  const bool drag = options_.drag;
  const bool periodic = box_.Any();
  auto pick = [&]<class C, class R>() {
    history_size_ = Model<C, R>::kHistorySize;
    if (periodic)
      forces_on_chunk_ = drag ? &Simulation::ForcesOnChunk<Model<C, R>, KaskasDrag, true>
                              : &Simulation::ForcesOnChunk<Model<C, R>, NoDrag, true>;
    else
      forces_on_chunk_ = drag ? &Simulation::ForcesOnChunk<Model<C, R>, KaskasDrag, false>
                              : &Simulation::ForcesOnChunk<Model<C, R>, NoDrag, false>;
  };
  auto pick_rolling = [&]<class C>() {
    switch (options_.rolling) {
      case RollingChoice::kNone:
        pick.template operator()<C, NoRolling>();
        break;
      case RollingChoice::kConstantTorque:
        pick.template operator()<C, RollingConstantTorque>();
        break;
      case RollingChoice::kElasticPlastic:
        pick.template operator()<C, RollingElasticPlastic>();
        break;
    }
  };
  switch (options_.cohesion) {
    case CohesionChoice::kNone:
      pick_rolling.template operator()<NoCohesion>();
      break;
    case CohesionChoice::kSjkr:
      pick_rolling.template operator()<CohesionSjkr>();
      break;
    case CohesionChoice::kSjkr2:
      pick_rolling.template operator()<CohesionSjkr2>();
      break;
  }
}

void Simulation::ComputeForces() {
  const int nt = ForceThreads();
  const std::size_t n = particles_.size();
#pragma omp parallel num_threads(nt) if (nt > 1)
  {
    const int t = omp_get_thread_num();
    ForcesOnChunks(t);
    ReduceForces(n * t / nt, n * (t + 1) / nt);
  }
  FinishForces();
}

void Simulation::ForcesOnChunks(int t) {
  (this->*forces_on_chunk_)(t, t);  // one chunk per thread (UpdatePartition)
  if (partition_.size() > 2) {
#pragma omp barrier
  }
}

void Simulation::ReduceForces(std::size_t begin, std::size_t end) {
  Particles& p = particles_;
  double* const out[6] = {p.fx.data(), p.fy.data(), p.fz.data(),
                          p.tx.data(), p.ty.data(), p.tz.data()};
  // F and T in chunk order: chunk 0's value, then + chunk 1's, ... Outside its window a chunk's
  // value is +0.0, and adding +0.0 to a sum that started at +0.0 changes no bit (such a sum is
  // never -0.0), so it is skipped. One chunk: F and T are its sums, bit for bit.
  for (std::size_t s = 0; s < window_.size(); ++s) {
    std::vector<double>& buf = buffers_[s];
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
    for (std::size_t q = b; q < e; ++q) {
      double* f = in + 6 * (q - lo);
      for (int c = 0; c < 6; ++c) out[c][q] = s == 0 ? f[c] : out[c][q] + f[c];
      for (int c = 0; c < 6; ++c) f[c] = 0.0;  // zero again for the next step
    }
  }
}

void Simulation::FinishForces() {
  stats_.max_overlap_fraction = 0.0;
  stats_.pair_contacts = stats_.wall_contacts = 0;
  for (std::size_t c = 0; c + 1 < partition_.size(); ++c) {
    const ThreadSlot& s = slots_[c];
    if (s.max_ratio > stats_.max_overlap_fraction) {
      stats_.max_overlap_fraction = s.max_ratio;
      stats_.max_overlap_particle = s.max_id;
    }
    stats_.pair_contacts += s.pairs;
    stats_.wall_contacts += s.walls;
  }
}

template <class M, class Drag, bool kPeriodic>
void Simulation::ForcesOnChunk(int chunk, int t) {
  Particles& p = particles_;
  const double dt = options_.time_step;
  const ContactSettings settings = options_.contact;
  const FluidOptions fluid = options_.fluid;
  const Vec3 g = options_.gravity;
  const int hs = history_size_;
  const PeriodicBox box = box_;
  constexpr bool kRolling = M::RollingModel::kEnabled;
  const std::size_t n_materials = materials_.size();
  // One material for every particle (the usual case, uniform_ set at each build): the kernel
  // reads one parameter set.
  const PairParameters* params = uniform_ && p.size() > 0
                                     ? &materials_.Pair(p.material[0], p.material[0])
                                     : &materials_.Pair(0, 0);
  // The chunk adds into its buffer: F and T of particle q interleaved at 6 (q - lo), so that the
  // reaction on a partner touches one or two cache lines instead of six.
  double* const f6 = buffers_[chunk].data();
  const std::size_t lo = window_[chunk];
  double my_max = 0.0;
  std::uint32_t my_id = 0;
  std::size_t my_pairs = 0, my_walls = 0;
  ForceBatch& fb = batches_[t];
  PairBatch& batch = fb.pairs;
  std::vector<std::uint32_t>& owner_end = fb.owner_end;
  owner_end.resize(batch.capacity());
  batch.Clear();
  std::size_t first = partition_[chunk];  // first owner in the batch
  const PairBatchParticles view{p.vx.data(), p.vy.data(), p.vz.data(),     p.wx.data(),
                                p.wy.data(), p.wz.data(), p.radius.data(), p.mass.data()};

  // Evaluates the batch, then adds its contacts, the walls and the body forces of owners
  // [first, last) in list order: the same additions in the same order as one loop over
  // contacts, so the sums are bitwise those of the per-contact loop.
  auto flush = [&](std::size_t last) {
    if constexpr (kRolling)
      EvaluatePairBatchScalar<M>(batch, view, params, uniform_, settings, dt, pairs_.history.data(),
                                 hs);
    else
      EvaluatePairBatch(options_.cohesion, uniform_, batch, view, params, settings, dt);
    const std::size_t count = batch.size();
    const std::uint32_t* b_owner = batch.owner();
    // The tangential history back into the list, in a pass of its own: the force loop below then
    // holds fewer pointers (they spilled to the stack when this was part of it).
    if constexpr (!kRolling) {
      static_assert(M::kHistorySize == 3, "the batch carries three history values");
      const double* __restrict h0 = batch.col(PairBatch::kH0);
      const double* __restrict h1 = batch.col(PairBatch::kH1);
      const double* __restrict h2 = batch.col(PairBatch::kH2);
      const std::uint32_t* __restrict entry = batch.entry();
      double* __restrict hist = pairs_.history.data();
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
    const std::uint32_t* __restrict partner = batch.partner();
    std::size_t k = 0;
    for (std::size_t i = first; i < last; ++i) {
      Vec3 fi, ti;
      for (const std::size_t k_end = owner_end[i - first]; k < k_end; ++k) {
        fi += Vec3{bfx[k], bfy[k], bfz[k]};
        ti += Vec3{btix[k], btiy[k], btiz[k]};
        double* const fj = f6 + 6 * (partner[k] - lo);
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
      const std::uint32_t w_begin = wall_list_.offset[i], w_end = wall_list_.offset[i + 1];
      if (w_begin == w_end && !Drag::kEnabled && !fluid.buoyancy) {
        AddOwner(f6 + 6 * (i - lo), fi, ti);
        continue;
      }
      const Vec3 xi{p.x[i], p.y[i], p.z[i]};
      const Vec3 vi{p.vx[i], p.vy[i], p.vz[i]};
      const double ri = p.radius[i], mi = p.mass[i];
      for (std::uint32_t e = w_begin; e < w_end; ++e) {
        const Wall& wall = walls_[wall_list_.partner[e]];
        double* h = wall_list_.History(e);
        const WallProximity q = wall.Query(xi, ri);
        if (!q.near) {
          for (int c = 0; c < hs; ++c) h[c] = 0.0;
          continue;
        }
        ContactGeometry geo = MakeWallContact(q.normal, q.distance, ri, mi);
        geo.velocity_rel = vi;
        geo.omega_i = Vec3{p.wx[i], p.wy[i], p.wz[i]};
        const ContactResult res =
            M::Evaluate(geo, materials_.Pair(p.material[i], wall.material()), settings, dt, h);
        fi += res.force;
        ti += res.torque_i;
        const double ratio = geo.overlap / ri;
        if (ratio > my_max) {
          my_max = ratio;
          my_id = p.id[i];
        }
        ++my_walls;
      }
      if constexpr (Drag::kEnabled) fi += Drag::Force(vi, 2.0 * ri, fluid);
      if (fluid.buoyancy) fi += (-fluid.density * 4.0 / 3.0 * kPi * ri * ri * ri) * g;
      AddOwner(f6 + 6 * (i - lo), fi, ti);
    }
    batch.Clear();
    first = last;
  };

  // Gathers the touching pairs of consecutive owners into the batch (open contacts lose their
  // history here), flushing whenever the next owner might not fit. Column pointers are held in
  // locals, and the particle arrays are restrict (nothing writes them here), so that the stores
  // into the batch do not force reloads.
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
  const std::uint32_t* __restrict partner = pairs_.partner.data();
  double* __restrict hist = pairs_.history.data();
  std::size_t k = 0;  // filled slots of the batch
  for (std::size_t i = partition_[chunk]; i < partition_[chunk + 1]; ++i) {
    const std::uint32_t e_begin = pairs_.offset[i], e_end = pairs_.offset[i + 1];
    if (k + (e_end - e_begin) > batch.capacity() || i - first == batch.capacity()) {
      batch.Resize(k);
      flush(i);
      k = 0;
      if (e_end - e_begin > batch.capacity()) {
        batch.Reserve(e_end - e_begin);
        owner_end.resize(batch.capacity());
        bind();
      }
    }
    const double xi = x[i], yi = y[i], zi = z[i], ri = rad[i];
    const std::size_t pair_row = static_cast<std::size_t>(mat[i]) * n_materials;
    std::uint32_t* b_entry = batch.entry();
    std::uint32_t* b_owner = batch.owner();
    std::uint32_t* b_partner = batch.partner();
    std::uint32_t* b_pair = batch.pair();
    for (std::uint32_t e = e_begin; e < e_end; ++e) {
      const std::uint32_t j = partner[e];
      Vec3 d{xi - x[j], yi - y[j], zi - z[j]};
      if constexpr (kPeriodic) d = box.Image(d);
      const double r2 = Dot(d, d);
      const double rsum = ri + rad[j];
      double* h = hist + static_cast<std::size_t>(e) * hs;
      if (r2 >= rsum * rsum) {
        for (int c = 0; c < hs; ++c) h[c] = 0.0;  // contact open: history reset
        continue;
      }
      col[PairBatch::kDx][k] = d.x;
      col[PairBatch::kDy][k] = d.y;
      col[PairBatch::kDz][k] = d.z;
      col[PairBatch::kR2][k] = r2;
      if constexpr (!kRolling) {
        col[PairBatch::kH0][k] = h[0];
        col[PairBatch::kH1][k] = h[1];
        col[PairBatch::kH2][k] = h[2];
      }
      b_owner[k] = static_cast<std::uint32_t>(i);
      b_entry[k] = e;
      b_partner[k] = j;
      b_pair[k] = static_cast<std::uint32_t>(pair_row + mat[j]);
      ++k;
    }
    owner_end[i - first] = static_cast<std::uint32_t>(k);
  }
  batch.Resize(k);
  flush(partition_[chunk + 1]);
  ThreadSlot& slot = slots_[chunk];
  slot.max_ratio = my_max;
  slot.max_id = my_id;
  slot.pairs = my_pairs;
  slot.walls = my_walls;
}

}  // namespace silo::dem
