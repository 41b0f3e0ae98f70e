#include "silo/dem/neighbor_list.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace silo::dem {

namespace {
constexpr std::size_t kMaxCellsPerParticle = 8;  // caps the grid for very sparse systems
}

void CellList::Build(const Particles& p, double cell_size, const PeriodicBox& box) {
  box_ = box;
  const std::size_t n = p.size();
  double hi[3] = {0, 0, 0};
  if (n == 0) {
    cell_start_.assign(2, 0);
    sorted_.clear();
    cell_of_.clear();
    dims_[0] = dims_[1] = dims_[2] = 1;
    return;
  }
  const Column<double>* c[3] = {&p.x, &p.y, &p.z};
  for (int d = 0; d < 3; ++d) {
    const auto [mn, mx] = std::minmax_element(c[d]->begin(), c[d]->end());
    lo_[d] = *mn;
    hi[d] = *mx;
  }
  // A periodic axis is binned over its box: L / dims_ >= size, so the 3 x 3 x 3 neighbourhood
  // (wrapped) still holds every pair closer than the cutoff.
  for (int d = 0; d < 3; ++d)
    if (box_.Periodic(d)) lo_[d] = box_.lo[d];
  // Enlarge cells until the grid has at most kMaxCellsPerParticle cells per particle.
  double size = cell_size;
  // Counted in double and converted only once they fit: a particle far away must not overflow.
  for (;;) {
    double cells = 1, dims[3];
    for (int d = 0; d < 3; ++d) {
      dims[d] = box_.Periodic(d) ? std::max(1.0, std::floor(box_.length[d] / size))
                                 : std::max(1.0, std::floor((hi[d] - lo_[d]) / size) + 1.0);
      cells *= dims[d];
    }
    if (cells <= double(kMaxCellsPerParticle * n + 27)) {
      for (int d = 0; d < 3; ++d) dims_[d] = static_cast<int>(dims[d]);
      break;
    }
    size *= cells > 1e30 ? std::cbrt(cells / double(kMaxCellsPerParticle * n + 27)) : 1.26;
  }
  for (int d = 0; d < 3; ++d)
    inv_cell_[d] = box_.Periodic(d) ? dims_[d] / box_.length[d] : 1.0 / size;
  const std::size_t cells = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];
  cell_start_.assign(cells + 1, 0);
  cell_of_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    int ijk[3];
    for (int d = 0; d < 3; ++d)
      ijk[d] = static_cast<int>(
          std::clamp(std::floor(((*c[d])[i] - lo_[d]) * inv_cell_[d]), 0.0, double(dims_[d] - 1)));
    const std::uint32_t cell =
        static_cast<std::uint32_t>((ijk[2] * dims_[1] + ijk[1]) * dims_[0] + ijk[0]);
    cell_of_[i] = cell;
    ++cell_start_[cell + 1];
  }
  std::partial_sum(cell_start_.begin(), cell_start_.end(), cell_start_.begin());
  sorted_.resize(n);
  std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) sorted_[fill[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
}

std::vector<std::uint32_t> CellList::CellOrder() const {
  if (!OrderUsesStrips()) return sorted_;
  // As many rows as fit kStripCells, then spread evenly over the strips that takes.
  const int most_rows = std::max(1, kStripCells / dims_[0]);
  const int strips = (dims_[1] + most_rows - 1) / most_rows;
  const int rows = (dims_[1] + strips - 1) / strips;  // y rows per strip (the last may have fewer)
  std::vector<std::uint32_t> order;
  order.reserve(sorted_.size());
  for (int y0 = 0; y0 < dims_[1]; y0 += rows)
    for (int cz = 0; cz < dims_[2]; ++cz)
      for (int cy = y0; cy < std::min(dims_[1], y0 + rows); ++cy) {
        // The cells of row (cy, cz) are consecutive in cell index, so the row is one range.
        const std::size_t row = (static_cast<std::size_t>(cz) * dims_[1] + cy) * dims_[0];
        order.insert(order.end(), sorted_.begin() + cell_start_[row],
                     sorted_.begin() + cell_start_[row + dims_[0]]);
      }
  return order;
}

void CellList::BuildPairList(const Particles& p, double skin, int threads, ContactList& out) const {
  // The periodic variant is a separate instantiation so that the bounded path keeps its loop.
  if (box_.Any())
    BuildPairListImpl<true>(p, skin, threads, out);
  else
    BuildPairListImpl<false>(p, skin, threads, out);
}

int CellList::NeighbourCells(int c, int d, int* out) const {
  int k = 0;
  if (!box_.Periodic(d)) {
    for (int v = std::max(0, c - 1); v <= std::min(dims_[d] - 1, c + 1); ++v) out[k++] = v;
  } else if (dims_[d] < 3) {  // fewer than three cells: each once (the minimum image decides)
    for (int v = 0; v < dims_[d]; ++v) out[k++] = v;
  } else {
    out[k++] = (c + dims_[d] - 1) % dims_[d];
    out[k++] = c;
    out[k++] = (c + 1) % dims_[d];
  }
  return k;
}

template <bool kPeriodic>
void CellList::BuildPairListImpl(const Particles& p, double skin, int threads,
                                 ContactList& out) const {
  const std::size_t n = p.size();
  threads = std::max(1, threads);
  std::vector<std::vector<std::uint32_t>> part(threads);
  std::vector<std::uint32_t> count(n, 0);
  const double* x = p.x.data();
  const double* y = p.y.data();
  const double* z = p.z.data();
  const double* r = p.radius.data();
  const std::uint32_t* id = p.id.data();
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    const int t = omp_get_thread_num();
    const int nt = omp_get_num_threads();
    const std::size_t begin = n * t / nt, end = n * (t + 1) / nt;
    auto& mine = part[t];
    std::size_t len = 0;  // partners found so far; mine holds room beyond them
    for (std::size_t i = begin; i < end; ++i) {
      const std::size_t first = len;
      const std::uint32_t cell = cell_of_[i];
      const int cx = static_cast<int>(cell % dims_[0]);
      const int cy = static_cast<int>((cell / dims_[0]) % dims_[1]);
      const int cz = static_cast<int>(cell / (static_cast<std::size_t>(dims_[0]) * dims_[1]));
      int nx[3], ny[3], nz[3];
      const int cnx = NeighbourCells(cx, 0, nx), cny = NeighbourCells(cy, 1, ny),
                cnz = NeighbourCells(cz, 2, nz);
      for (int az = 0; az < cnz; ++az)
        for (int ay = 0; ay < cny; ++ay)
          for (int ax = 0; ax < cnx; ++ax) {
            const int kx = nx[ax], ky = ny[ay], kz = nz[az];
            const std::size_t nc = (static_cast<std::size_t>(kz) * dims_[1] + ky) * dims_[0] + kx;
            const std::uint32_t s_begin = cell_start_[nc], s_end = cell_start_[nc + 1];
            if (mine.size() < len + (s_end - s_begin))
              mine.resize(std::max(2 * mine.size(), len + (s_end - s_begin)));
            std::uint32_t* const found = mine.data();
            // Branch-free: every candidate is written at slot len, and only a partner advances
            // len. Both tests are unpredictable (ids are in no order within a cell after a sort,
            // and about one candidate in five lies within the cut-off), and as branches they
            // made this loop about 14 % of a discharge's time on one thread (docs/dem.md,
            // eleventh pass). The partners and their order are those of the branching loop.
            for (std::uint32_t s = s_begin; s < s_end; ++s) {
              const std::uint32_t j = sorted_[s];
              double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
              if constexpr (kPeriodic) {
                dx = box_.Image(dx, 0);
                dy = box_.Image(dy, 1);
                dz = box_.Image(dz, 2);
              }
              const double cut = r[i] + r[j] + skin;
              found[len] = j;
              len += static_cast<std::size_t>(id[j] > id[i]) &
                     static_cast<std::size_t>(dx * dx + dy * dy + dz * dz < cut * cut);
            }
          }
      count[i] = static_cast<std::uint32_t>(len - first);
    }
    mine.resize(len);
  }
  out.offset.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) out.offset[i + 1] = out.offset[i] + count[i];
  out.partner.clear();
  for (int t = 0; t < threads; ++t)
    out.partner.insert(out.partner.end(), part[t].begin(), part[t].end());
  out.key.resize(out.partner.size());
  for (std::size_t e = 0; e < out.partner.size(); ++e) out.key[e] = id[out.partner[e]];
  out.history.assign(out.partner.size() * out.history_size, 0.0);
}

void BuildPairListBruteForce(const Particles& p, double skin, ContactList& out,
                             const PeriodicBox& box) {
  const std::size_t n = p.size();
  out.offset.assign(n + 1, 0);
  out.partner.clear();
  out.key.clear();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      if (p.id[j] <= p.id[i]) continue;
      const double dx = box.Image(p.x[i] - p.x[j], 0), dy = box.Image(p.y[i] - p.y[j], 1),
                   dz = box.Image(p.z[i] - p.z[j], 2);
      const double cut = p.radius[i] + p.radius[j] + skin;
      if (dx * dx + dy * dy + dz * dz < cut * cut) {
        out.partner.push_back(static_cast<std::uint32_t>(j));
        out.key.push_back(p.id[j]);
      }
    }
    out.offset[i + 1] = static_cast<std::uint32_t>(out.partner.size());
  }
  out.history.assign(out.partner.size() * out.history_size, 0.0);
}

void BuildWallList(const Particles& p, const Walls& walls, double skin, ContactList& out,
                   int threads) {
  const std::size_t n = p.size();
  threads = std::max(1, threads);
  out.offset.assign(n + 1, 0);
  // Contiguous owner ranges per thread, joined in thread order: the list is the serial one.
  std::vector<std::vector<std::uint32_t>> part(static_cast<std::size_t>(threads));
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    const int t = omp_get_thread_num();
    const int nt = omp_get_num_threads();
    auto& mine = part[t];
    mine.clear();
    for (std::size_t i = n * t / nt, end = n * (t + 1) / nt; i < end; ++i) {
      const Vec3 pos = p.Position(i);
      std::uint32_t c = 0;
      for (std::size_t w = 0; w < walls.size(); ++w) {
        if (!walls[w].active) continue;
        if (walls[w].Query(pos, p.radius[i] + skin).near) {
          mine.push_back(static_cast<std::uint32_t>(w));
          ++c;
        }
      }
      out.offset[i + 1] = c;
    }
  }
  for (std::size_t i = 0; i < n; ++i) out.offset[i + 1] += out.offset[i];
  out.partner.clear();
  for (const auto& mine : part) out.partner.insert(out.partner.end(), mine.begin(), mine.end());
  out.key = out.partner;  // a wall entry's key is its wall index
  out.history.assign(out.partner.size() * out.history_size, 0.0);
}

void SortEntriesByKey(ContactList& list) {
  const int hs = list.history_size;
  for (std::size_t i = 0; i < list.owners(); ++i) {
    const std::uint32_t b = list.offset[i], e = list.offset[i + 1];
    std::vector<std::uint32_t> idx(e - b);
    std::iota(idx.begin(), idx.end(), b);
    std::sort(idx.begin(), idx.end(), [&](auto a, auto c) { return list.key[a] < list.key[c]; });
    std::vector<std::uint32_t> partner, key;
    std::vector<double> hist;
    for (auto k : idx) {
      partner.push_back(list.partner[k]);
      key.push_back(list.key[k]);
      hist.insert(hist.end(), list.History(k), list.History(k) + hs);
    }
    std::copy(partner.begin(), partner.end(), list.partner.begin() + b);
    std::copy(key.begin(), key.end(), list.key.begin() + b);
    std::copy(hist.begin(), hist.end(), list.history.begin() + static_cast<std::size_t>(b) * hs);
  }
}

}  // namespace silo::dem
