// Particle-particle contacts evaluated in batches of structure-of-arrays columns, so that the
// contact law runs as one vectorised loop (SSE2 / AVX2 / AVX-512 lanes) instead of one call per
// contact. The force loop (openmp_force_evaluator.cpp) gathers the touching pairs of a run of
// owners into a PairBatch, EvaluatePairBatch() computes every contact's force and torques, and the
// loop then adds them to the particles in list order, exactly as the per-contact loop did.
//
// Contract: EvaluatePairBatch computes, lane by lane, the same IEEE operations in the same order
// as MakePairContact + ContactModel<Cohesion, NoRolling>::Evaluate (contact_geometry.hpp,
// contact_model.hpp); only the two branches of the Coulomb limit are both computed and one is
// selected. Without contraction into fused multiply-adds (silo_dem is built with
// -ffp-contract=off) the results are therefore bitwise those of the scalar kernel on every
// instruction set; tests/dem/pair_batch_test.cpp checks this on random contacts. Rolling models
// (history beyond the tangential shear, branches of their own) use the scalar kernel per contact
// (EvaluatePairBatchScalar), the reference the batched path is tested against.
//
// The layout follows the SoA contact batches of GPU DEM codes (e.g. MFiX-Exa, LAMMPS KOKKOS
// GRANULAR): one column per quantity, `capacity` entries each, 64-byte aligned.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>

#include "silo/dem/contact_model.hpp"

namespace silo::dem {

class PairBatch {
 public:
  // Particle and parameter indices as wide as the kernel's doubles: GCC takes a loop's vector
  // length from its narrowest type, and with 32-bit indices it chose twice the doubles' width
  // (AVX2: 8 contacts per iteration, every value in two registers, a third of the instructions
  // spills; and batches padded to 4 still ran an epilogue). With 64-bit ones it is 8, 4 or 2.
  using Index = std::uint64_t;
  // Inputs: separation x_i - x_j (minimum image) and its square, tangential history (updated in
  // place); the kernel reads radii, masses and velocities of i and j from the particle arrays by
  // index (vector gathers), so the gather loop stores only these 7 values per contact. Outputs:
  // force on i, torques on i and j, overlap / min(R_i, R_j) (the watchdog's ratio).
  enum Column : int {
    kDx,
    kDy,
    kDz,
    kR2,
    kH0,
    kH1,
    kH2,
    kFx,
    kFy,
    kFz,
    kTix,
    kTiy,
    kTiz,
    kTjx,
    kTjy,
    kTjz,
    kRatio,
    kColumns
  };

  explicit PairBatch(std::size_t capacity = 512) { Reserve(capacity); }
  // A copy is an empty batch of the same capacity: the contents live only within one flush.
  PairBatch(const PairBatch& o) { Reserve(o.capacity_); }
  PairBatch& operator=(const PairBatch& o) {
    Reserve(o.capacity_);
    size_ = 0;
    return *this;
  }
  PairBatch(PairBatch&&) noexcept = default;
  PairBatch& operator=(PairBatch&&) noexcept = default;
  std::size_t capacity() const { return capacity_; }
  std::size_t MemoryBytes() const {
    // The columns, then per slot the entry (4 B), owner, partner and pair (8 B each) and the
    // owner ends (4 B).
    return capacity_ ? stride_ * kSlots * 8 : 0;
  }
  std::size_t size() const { return size_; }
  void Clear() { size_ = 0; }
  /// Grows the columns to hold at least `capacity` contacts (keeps nothing).
  void Reserve(std::size_t capacity) {
    if (capacity <= capacity_) return;
    capacity_ = (capacity + 7) / 8 * 8;
    // Columns at least one cache line further apart than their length, and an odd number of
    // lines apart: a stride of a multiple of 4 KiB maps entry k of every column into the same L1
    // set, and the gather loop, which writes 20 columns at one k, then runs at a third of the
    // speed of the per-contact loop (measured). With an odd number of lines, the slots below
    // lie at distinct offsets within a 4 KiB page (64 lines) for any capacity.
    stride_ = capacity_ + 8;
    if ((stride_ / 8) % 2 == 0) stride_ += 8;
    // One block: the columns and then the five index arrays, each in a slot of the same
    // stride, so that entry k of the 22 arrays lies at 22 different offsets within a 4 KiB
    // page, whatever addresses malloc returns. As six allocations, thread 1's batch got its
    // owner, partner and pair arrays at the page offsets of the dy, dz and r2 columns, which the
    // gather loop writes at the same k, and that thread ran a third slower than thread 0 on
    // equal work; swapping the two threads' batches swapped which thread was slow. The likely
    // mechanism is 4K aliasing (loads waiting on unrelated stores with the same page offset);
    // this guest has no counters to show it. Two threads then made 1.25-1.4x one thread at
    // 20,000 instead of 1.8x, varying with where malloc put the arrays (docs/dem.md, twelfth
    // pass).
    block_ = Allocate<std::byte>(kSlots * stride_ * 8);
    entry_ = Slot<std::uint32_t>(kColumns);
    owner_ = Slot<Index>(kColumns + 1);
    partner_ = Slot<Index>(kColumns + 2);
    pair_ = Slot<Index>(kColumns + 3);
    owner_end_ = Slot<std::uint32_t>(kColumns + 4);
    size_ = 0;
  }
  double* col(Column c) { return Slot<double>(c); }
  const double* col(Column c) const { return const_cast<PairBatch*>(this)->col(c); }
  std::uint32_t* entry() { return entry_; }  ///< list entry of each contact
  Index* owner() { return owner_; }          ///< index i of each contact
  Index* partner() { return partner_; }      ///< index j of each contact
  Index* pair() { return pair_; }            ///< index into the PairParameters table
  /// Batch end of each owner of the run the batch holds (the caller's bookkeeping: owner q of
  /// the run has the slots [owner_end()[q - 1], owner_end()[q])); one per slot suffices, since a
  /// run holds at most capacity() owners.
  std::uint32_t* owner_end() { return owner_end_; }
  /// Appends one slot and returns its index (capacity must suffice).
  std::size_t Push() { return size_++; }
  /// Sets the number of filled slots (<= capacity), for loops that fill the columns directly.
  void Resize(std::size_t size) { size_ = size; }
  /// Copies the last contact into the slots up to the next multiple of `lanes` (<= capacity,
  /// which is a multiple of 8) and returns that count; size() is unchanged. A vector loop over
  /// the padded count has no remainder; the copies' results are scratch.
  std::size_t PadTo(std::size_t lanes) {
    if (size_ == 0 || lanes <= 1) return size_;
    const std::size_t padded = std::min(capacity_, (size_ + lanes - 1) / lanes * lanes);
    const std::size_t last = size_ - 1;
    for (std::size_t q = size_; q < padded; ++q) {
      for (int c = 0; c < kColumns; ++c)
        col(static_cast<Column>(c))[q] = col(static_cast<Column>(c))[last];
      entry_[q] = entry_[last];
      owner_[q] = owner_[last];
      partner_[q] = partner_[last];
      pair_[q] = pair_[last];
    }
    return padded;
  }

 private:
  // The block on cache lines of its own (64 B aligned, its size rounded up to 64 B; a slot is
  // stride_ * 8 B, a whole number of lines). Each thread fills its own batch, and malloc puts
  // blocks side by side: a line shared with another thread's batch would move between the
  // cores at every write, as the batch objects themselves did (openmp_force_evaluator.hpp,
  // ForceBatch).
  static constexpr std::size_t kLine = 64;
  struct AlignedDelete {
    void operator()(void* p) const { ::operator delete[](p, std::align_val_t{kLine}); }
  };
  template <class T>
  using Array = std::unique_ptr<T[], AlignedDelete>;
  template <class T>
  static Array<T> Allocate(std::size_t count) {
    const std::size_t bytes = (sizeof(T) * count + kLine - 1) / kLine * kLine;
    return Array<T>(static_cast<T*>(::operator new[](bytes, std::align_val_t{kLine})));
  }
  static constexpr int kSlots = kColumns + 5;  // the columns, then the five index arrays
  template <class T>                           // slot s as an array of T (8 bytes or fewer each)
  T* Slot(int s) {
    return reinterpret_cast<T*>(block_.get() + static_cast<std::size_t>(s) * stride_ * 8);
  }
  Array<std::byte> block_;
  std::uint32_t *entry_ = nullptr, *owner_end_ = nullptr;
  Index *owner_ = nullptr, *partner_ = nullptr, *pair_ = nullptr;
  std::size_t capacity_ = 0, stride_ = 0, size_ = 0;
};

/// The particle arrays the kernel reads by index (particles.hpp).
struct PairBatchParticles {
  const double *vx, *vy, *vz, *wx, *wy, *wz, *radius, *mass;
};

/// Vectorised kernel: ContactModel<Cohesion, NoRolling> on every contact of `b`. `params` is the
/// PairParameters table indexed by b.pair(); with kUniform every contact uses params[0]. With
/// kMonodisperse every particle has the radius and the mass of particle 0 (the caller checks):
/// the kernel then reads neither per contact, and the effective radius and mass are computed
/// once, by the same operations on the same values, so the results are bitwise the same.
template <class Cohesion, bool kUniform, bool kMonodisperse = false>
inline void EvaluatePairBatchSimd(PairBatch& b, const PairBatchParticles& q,
                                  const PairParameters* params, const ContactSettings& s,
                                  double dt) {
  const std::size_t count = b.size();
  const bool no_tension = s.no_tension;
  const bool net_basis = s.coulomb_basis == CoulombBasis::kNetNormalForce;
  const double* __restrict dx = b.col(PairBatch::kDx);
  const double* __restrict dy = b.col(PairBatch::kDy);
  const double* __restrict dz = b.col(PairBatch::kDz);
  const double* __restrict r2 = b.col(PairBatch::kR2);
  const PairBatch::Index* __restrict own = b.owner();
  const PairBatch::Index* __restrict par = b.partner();
  const double* __restrict vx = q.vx;
  const double* __restrict vy = q.vy;
  const double* __restrict vz = q.vz;
  const double* __restrict wx = q.wx;
  const double* __restrict wy = q.wy;
  const double* __restrict wz = q.wz;
  const double* __restrict rad = q.radius;
  const double* __restrict mass = q.mass;
  double* __restrict h0 = b.col(PairBatch::kH0);
  double* __restrict h1 = b.col(PairBatch::kH1);
  double* __restrict h2 = b.col(PairBatch::kH2);
  double* __restrict fx = b.col(PairBatch::kFx);
  double* __restrict fy = b.col(PairBatch::kFy);
  double* __restrict fz = b.col(PairBatch::kFz);
  double* __restrict tix = b.col(PairBatch::kTix);
  double* __restrict tiy = b.col(PairBatch::kTiy);
  double* __restrict tiz = b.col(PairBatch::kTiz);
  double* __restrict tjx = b.col(PairBatch::kTjx);
  double* __restrict tjy = b.col(PairBatch::kTjy);
  double* __restrict tjz = b.col(PairBatch::kTjz);
  double* __restrict ratio = b.col(PairBatch::kRatio);
  const PairBatch::Index* __restrict pair = b.pair();
  // Two loops per block of kBlock contacts, the geometry and normal force, then the tangential
  // force: the same operations in the same order as one loop (bitwise the same), each loop body
  // about half as long, with fewer spills from the 16 AVX2 registers; measured 1.13-1.17x on
  // BM_PairBatchKernel (Zen 3; blocks of 16 and 64 no better, a third loop slower; docs/dem.md,
  // seventh pass). The 12 values passed between the loops stay in L1 (3 kB on the stack).
  constexpr std::size_t kBlock = 32;
  // Monodisperse: the one radius and mass, and their effective values, outside the loops.
  const bool one_size = kMonodisperse && count > 0;
  const double R0 = one_size ? rad[0] : 0.0, m0 = one_size ? mass[0] : 0.0;
  const double radius_eff0 = one_size ? R0 * R0 / (R0 + R0) : 0.0;
  const double mass_eff0 = one_size ? m0 * m0 / (m0 + m0) : 0.0;
  alignas(64) double t_nx[kBlock], t_ny[kBlock], t_nz[kBlock], t_vtx[kBlock], t_vty[kBlock],
      t_vtz[kBlock], t_fn[kBlock], t_fc[kBlock], t_srd[kBlock], t_q[kBlock], t_li[kBlock],
      t_lj[kBlock];
  for (std::size_t k0 = 0; k0 < count; k0 += kBlock) {
    const std::size_t n = std::min(kBlock, count - k0);
#pragma omp simd
    for (std::size_t m = 0; m < n; ++m) {
      const std::size_t k = k0 + m;
      const PairParameters& p = params[kUniform ? 0 : pair[k]];
      const std::size_t i = own[k], j = par[k];
      // MakePairContact (contact_geometry.hpp), term by term.
      const double r = std::sqrt(r2[k]);
      const double inv_r = 1.0 / r;
      const double nx = dx[k] * inv_r, ny = dy[k] * inv_r, nz = dz[k] * inv_r;
      const double Ri = kMonodisperse ? R0 : rad[i], Rj = kMonodisperse ? R0 : rad[j];
      const double dvx = vx[i] - vx[j], dvy = vy[i] - vy[j], dvz = vz[i] - vz[j];
      const double overlap = Ri + Rj - r;
      const double plane_distance = 0.5 * (r * r + Ri * Ri - Rj * Rj) * inv_r;
      const double radius_eff = kMonodisperse ? radius_eff0 : Ri * Rj / (Ri + Rj);
      const double mass_eff = kMonodisperse ? mass_eff0 : mass[i] * mass[j] / (mass[i] + mass[j]);
      const double lever_i = Ri - 0.5 * overlap;
      const double lever_j = Rj - 0.5 * overlap;
      // ContactModel::Evaluate: normal (NormalHertzTsuji::Evaluate).
      const double v_n = dvx * nx + dvy * ny + dvz * nz;
      const double sqrt_rd = std::sqrt(radius_eff * overlap);
      const double k_n = (4.0 / 3.0) * p.youngs_eff * sqrt_rd;
      const double damping_root = DampingRoot(mass_eff, sqrt_rd);
      const double gamma_n = p.damping_normal * damping_root;
      const double elastic = k_n * overlap;
      double f_n = elastic - gamma_n * v_n;
      f_n = (no_tension && f_n < 0.0) ? 0.0 : f_n;
      double f_coulomb = std::abs(f_n);
      if constexpr (Cohesion::kEnabled) {
        ContactGeometry g;
        g.overlap = overlap;
        g.plane_distance = plane_distance;
        g.radius_i = Ri;
        g.radius_eff = radius_eff;
        f_n -= Cohesion::Force(g, p.cohesion);
        f_coulomb = net_basis ? std::abs(f_n) : f_coulomb;
      }
      // Contact-point velocity: v_t = v_rel - v_n n - (lever_i w_i + lever_j w_j) x n.
      const double wlx = lever_i * wx[i] + lever_j * wx[j];
      const double wly = lever_i * wy[i] + lever_j * wy[j];
      const double wlz = lever_i * wz[i] + lever_j * wz[j];
      t_vtx[m] = dvx - v_n * nx - (wly * nz - wlz * ny);
      t_vty[m] = dvy - v_n * ny - (wlz * nx - wlx * nz);
      t_vtz[m] = dvz - v_n * nz - (wlx * ny - wly * nx);
      t_nx[m] = nx;
      t_ny[m] = ny;
      t_nz[m] = nz;
      t_fn[m] = f_n;
      t_fc[m] = f_coulomb;
      t_srd[m] = sqrt_rd;
      t_q[m] = damping_root;
      t_li[m] = lever_i;
      t_lj[m] = lever_j;
      ratio[k] = overlap / std::min(Ri, Rj);
    }
#pragma omp simd
    for (std::size_t m = 0; m < n; ++m) {
      const std::size_t k = k0 + m;
      const PairParameters& p = params[kUniform ? 0 : pair[k]];
      const double nx = t_nx[m], ny = t_ny[m], nz = t_nz[m];
      const double vtx = t_vtx[m], vty = t_vty[m], vtz = t_vtz[m];
      const double sqrt_rd = t_srd[m], f_n = t_fn[m];
      // TangentialMindlinHistory::Evaluate, both branches computed, one selected.
      double sx = h0[k] + vtx * dt, sy = h1[k] + vty * dt, sz = h2[k] + vtz * dt;
      const double sn = sx * nx + sy * ny + sz * nz;
      sx -= sn * nx;
      sy -= sn * ny;
      sz -= sn * nz;
      const double k_t = 8.0 * p.shear_eff * sqrt_rd;
      const double ex = -k_t * sx, ey = -k_t * sy, ez = -k_t * sz;
      const double f_shear2 = k_t * k_t * (sx * sx + sy * sy + sz * sz);
      const double f_limit = p.friction * t_fc[m];
      const bool slip = f_shear2 > f_limit * f_limit;  // then f_shear2 > 0
      const double scale = f_limit / std::sqrt(f_shear2);
      const double gx = ex * scale, gy = ey * scale, gz = ez * scale;
      const double gamma_t = p.damping_tangential * t_q[m];
      const double ftx = slip ? gx : ex - gamma_t * vtx;
      const double fty = slip ? gy : ey - gamma_t * vty;
      const double ftz = slip ? gz : ez - gamma_t * vtz;
      h0[k] = slip ? sx * scale : sx;
      h1[k] = slip ? sy * scale : sy;
      h2[k] = slip ? sz * scale : sz;
      // Result: force f_n n + f_t on i; torques -lever (n x f_t).
      fx[k] = f_n * nx + ftx;
      fy[k] = f_n * ny + fty;
      fz[k] = f_n * nz + ftz;
      const double cx = ny * ftz - nz * fty, cy = nz * ftx - nx * ftz, cz = nx * fty - ny * ftx;
      const double lever_i = t_li[m], lever_j = t_lj[m];
      tix[k] = -lever_i * cx;
      tiy[k] = -lever_i * cy;
      tiz[k] = -lever_i * cz;
      tjx[k] = -lever_j * cx;
      tjy[k] = -lever_j * cy;
      tjz[k] = -lever_j * cz;
    }
  }
}

/// Reference: MakePairContact + Model::Evaluate per contact (any composition, incl. rolling),
/// history read from and written to `history` (the list's, history_size per entry, by b.entry()).
template <class Model>
inline void EvaluatePairBatchScalar(PairBatch& b, const PairBatchParticles& q,
                                    const PairParameters* params, bool uniform,
                                    const ContactSettings& s, double dt, double* history,
                                    int history_size) {
  for (std::size_t k = 0; k < b.size(); ++k) {
    const std::size_t i = b.owner()[k], j = b.partner()[k];
    const double r = std::sqrt(b.col(PairBatch::kR2)[k]);
    ContactGeometry g = MakePairContact(
        {b.col(PairBatch::kDx)[k], b.col(PairBatch::kDy)[k], b.col(PairBatch::kDz)[k]}, r,
        q.radius[i], q.radius[j], q.mass[i], q.mass[j]);
    g.velocity_rel = Vec3{q.vx[i], q.vy[i], q.vz[i]} - Vec3{q.vx[j], q.vy[j], q.vz[j]};
    g.omega_i = {q.wx[i], q.wy[i], q.wz[i]};
    g.omega_j = {q.wx[j], q.wy[j], q.wz[j]};
    double* h = history + static_cast<std::size_t>(b.entry()[k]) * history_size;
    const ContactResult res = Model::Evaluate(g, params[uniform ? 0 : b.pair()[k]], s, dt, h);
    const Vec3 out[3] = {res.force, res.torque_i, res.torque_j};
    for (int v = 0; v < 3; ++v) {
      b.col(static_cast<PairBatch::Column>(PairBatch::kFx + 3 * v))[k] = out[v].x;
      b.col(static_cast<PairBatch::Column>(PairBatch::kFy + 3 * v))[k] = out[v].y;
      b.col(static_cast<PairBatch::Column>(PairBatch::kFz + 3 * v))[k] = out[v].z;
    }
    b.col(PairBatch::kRatio)[k] = g.overlap / std::min(q.radius[i], q.radius[j]);
  }
}

/// Doubles per vector of the EvaluatePairBatch variant the loader picks on this CPU: 8 for
/// AVX-512, 4 for AVX2, 2 for the baseline (pair_batch.cpp); batches are padded to a multiple.
std::size_t PairBatchLanes();

/// The vectorised kernel for the compositions without rolling resistance, compiled for several
/// instruction sets and picked at run time (pair_batch.cpp); `uniform`: params[0] for all;
/// `monodisperse`: every particle has the radius and mass of particle 0 (kMonodisperse above).
void EvaluatePairBatch(CohesionChoice cohesion, bool uniform, bool monodisperse, PairBatch& b,
                       const PairBatchParticles& q, const PairParameters* params,
                       const ContactSettings& s, double dt);

}  // namespace silo::dem
