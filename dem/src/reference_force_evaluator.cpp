// The reference force backend; what it does and why: reference_force_evaluator.hpp.
#include "silo/dem/reference_force_evaluator.hpp"

#include <algorithm>
#include <cmath>

#include "silo/dem/contact_geometry.hpp"

namespace silo::dem {

void ReferenceForceEvaluator::Configure(const ForceSettings& settings) {
  settings_ = settings;
  VisitForceModel(settings_, [&]<class M, class Drag, bool kPeriodic>() {
    history_size_ = M::kHistorySize;
    forces_ = &ReferenceForceEvaluator::Forces<M, Drag, kPeriodic>;
  });
}

void ReferenceForceEvaluator::Compute(int /*t*/, const ForceInputs& in) { (this->*forces_)(in); }

template <class M, class Drag, bool kPeriodic>
void ReferenceForceEvaluator::Forces(const ForceInputs& in) {
  Particles& p = in.particles;
  ContactList& pairs = in.contacts.pairs;
  const std::size_t n = p.size();
  const double dt = settings_.time_step;
  const ContactSettings& settings = settings_.contact;
  const FluidOptions& fluid = settings_.fluid;
  const Vec3 g = settings_.gravity;
  const int hs = history_size_;
  for (auto* f : {&p.fx, &p.fy, &p.fz, &p.tx, &p.ty, &p.tz}) std::fill(f->begin(), f->end(), 0.0);
  ForceStatistics stats;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 xi = p.Position(i), vi = p.Velocity(i), wi = p.AngularVelocity(i);
    const double ri = p.radius[i], mi = p.mass[i];
    Vec3 fi, ti;
    for (std::uint32_t e = pairs.offset[i]; e < pairs.offset[i + 1]; ++e) {
      const std::uint32_t j = pairs.partner[e];
      double* h = pairs.History(e);
      Vec3 d = xi - p.Position(j);
      if constexpr (kPeriodic) d = settings_.box.Image(d);
      const double r2 = Dot(d, d);
      const double rsum = ri + p.radius[j];
      if (r2 >= rsum * rsum) {
        for (int k = 0; k < hs; ++k) h[k] = 0.0;  // contact open: history reset
        continue;
      }
      ContactGeometry geo = MakePairContact(d, std::sqrt(r2), ri, p.radius[j], mi, p.mass[j]);
      geo.velocity_rel = vi - p.Velocity(j);
      geo.omega_i = wi;
      geo.omega_j = p.AngularVelocity(j);
      const ContactResult res =
          M::Evaluate(geo, in.materials.Pair(p.material[i], p.material[j]), settings, dt, h);
      fi += res.force;
      ti += res.torque_i;
      p.fx[j] -= res.force.x;
      p.fy[j] -= res.force.y;
      p.fz[j] -= res.force.z;
      p.tx[j] += res.torque_j.x;
      p.ty[j] += res.torque_j.y;
      p.tz[j] += res.torque_j.z;
      const double ratio = geo.overlap / std::min(ri, p.radius[j]);
      if (ratio > stats.max_overlap_fraction) {
        stats.max_overlap_fraction = ratio;
        stats.max_overlap_particle = p.id[i];
      }
      ++stats.pair_contacts;
    }
    stats.wall_contacts +=
        AddWallContacts<M>(in, i, xi, vi, wi, ri, mi, settings, dt, fi, ti,
                           &stats.max_overlap_fraction, &stats.max_overlap_particle);
    AddBodyForces<Drag>(vi, ri, fluid, g, fi);
    p.fx[i] += fi.x;
    p.fy[i] += fi.y;
    p.fz[i] += fi.z;
    p.tx[i] += ti.x;
    p.ty[i] += ti.y;
    p.tz[i] += ti.z;
  }
  stats_ = stats;
}

}  // namespace silo::dem
