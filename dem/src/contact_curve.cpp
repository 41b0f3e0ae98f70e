#include "silo/dem/contact_curve.hpp"

#include "silo/core/constants.hpp"
#include "silo/core/error.hpp"
#include "silo/core/validation.hpp"

namespace silo::dem {

bool ContactCurveOptions::IsValid(std::string* error) const {
  if (!material.IsValid(error)) return false;
  PairProperties pp;
  pp.restitution = restitution;
  if (!pp.IsValid(error)) return false;
  for (double k : cohesion)
    if (!Check(error, k >= 0.0, "cohesion", k, "must be >= 0 [J/m^3]")) return false;
  return Check(error, !cohesion.empty(), "cohesion", cohesion.size(), "needs at least one value") &&
         Check(error, diameter > 0.0, "diameter", diameter, "must be > 0 [m]") &&
         Check(error, max_overlap_fraction > 0.0 && max_overlap_fraction < 0.5,
               "max_overlap_fraction", max_overlap_fraction, "must be in (0, 0.5) [-]") &&
         Check(error, speed >= 0.0, "speed", speed, "must be >= 0 [m/s]") &&
         Check(error, points >= 2, "points", points, "must be >= 2");
}

namespace {
template <class Cohesion>
std::vector<ContactCurvePoint> Curve(const ContactCurveOptions& o) {
  using M = ContactModel<Cohesion, NoRolling>;
  const double R = 0.5 * o.diameter;
  const double m = o.material.density * 4.0 / 3.0 * kPi * R * R * R;
  std::vector<ContactCurvePoint> out;
  for (double k : o.cohesion) {
    MaterialTable table;
    PairProperties pp;
    pp.restitution = o.restitution;
    pp.friction = 0.0;
    pp.cohesion_energy_density = k;
    table.Add(o.material, pp);
    table.Finalize();
    const PairParameters& params = table.Pair(0, 0);
    for (int branch = 0; branch < 2; ++branch) {
      for (int s = 0; s < o.points; ++s) {
        double f = static_cast<double>(s + 1) / o.points;              // loading: (0, 1]
        if (branch == 1) f = 1.0 - static_cast<double>(s) / o.points;  // unloading: 1 .. > 0
        const double overlap = f * o.max_overlap_fraction * R;
        const double r = 2.0 * R - overlap;
        ContactGeometry g = MakePairContact({r, 0, 0}, r, R, R, m, m);
        // v_n = (v_i - v_j).n: negative while approaching (loading), positive while unloading.
        g.velocity_rel = {branch == 0 ? -o.speed : o.speed, 0, 0};
        double history[M::kHistorySize] = {};
        const ContactResult res = M::Evaluate(g, params, {}, 0.0, history);
        ContactCurvePoint pt;
        pt.cohesion = k;
        pt.branch = branch;
        pt.overlap = overlap;
        pt.normal_force = res.normal_force;
        const auto normal =
            NormalHertzTsuji::Evaluate(g.overlap, g.velocity_rel.x, g.radius_eff, g.mass_eff,
                                       params.youngs_eff, params.damping_normal, false);
        pt.elastic_force = normal.elastic;
        pt.damping_force = normal.force - normal.elastic;
        pt.cohesion_force = Cohesion::Force(g, k);
        out.push_back(pt);
      }
    }
  }
  return out;
}
}  // namespace

std::vector<ContactCurvePoint> ComputeContactCurve(const ContactCurveOptions& o) {
  RequireValid(o);
  switch (o.model) {
    case CohesionChoice::kNone:
      return Curve<NoCohesion>(o);
    case CohesionChoice::kSjkr:
      return Curve<CohesionSjkr>(o);
    case CohesionChoice::kSjkr2:
      return Curve<CohesionSjkr2>(o);
  }
  return {};
}

}  // namespace silo::dem
