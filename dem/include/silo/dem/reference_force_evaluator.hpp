// The reference force backend (force_evaluator.hpp): the plain per-contact loop on one thread.
// For each owner in index order, each touching pair of its list builds the contact geometry
// (MakePairContact, contact_geometry.hpp) and calls ContactModel::Evaluate (contact_model.hpp:
// Hertz + Tsuji, cohesion, Mindlin + Coulomb, rolling; the paper's Eqs. (4)-(5)); the force and
// torques go straight into the particle arrays, the partner's reaction with them, then the
// owner's walls, drag (Kaskas, Eqs. (7)-(9)) and buoyancy. No batches, buffers or partitions:
// the loop the optimised OpenMpForceEvaluator is checked against (tests/dem/force_evaluator_test),
// and, with the O(N^2) lists, the backend ForceBackend::kBruteForce. The sums are formed in the
// same order as the OpenMP backend's on one thread, so on the same lists the two agree bit for bit.
#pragma once

#include <cstddef>

#include "silo/dem/force_evaluator.hpp"

namespace silo::dem {

class ReferenceForceEvaluator final : public ForceEvaluator {
 public:
  void Configure(const ForceSettings& settings) override;
  int threads() const override { return 1; }
  int history_size() const override { return history_size_; }
  void Prepare(const ForceInputs&) override {}
  /// Every contact of every owner, into F and T (t is 0: one thread).
  void Compute(int t, const ForceInputs& in) override;
  /// Nothing to sum: Compute() wrote F and T.
  void Reduce(Particles&, std::size_t, std::size_t) override {}
  ForceStatistics Statistics() const override { return stats_; }
  std::size_t MemoryBytes() const override { return 0; }

 private:
  template <class Model, class Drag, bool kPeriodic>
  void Forces(const ForceInputs& in);

  ForceSettings settings_;
  int history_size_ = 3;
  void (ReferenceForceEvaluator::*forces_)(const ForceInputs&) = nullptr;
  ForceStatistics stats_;
};

}  // namespace silo::dem
