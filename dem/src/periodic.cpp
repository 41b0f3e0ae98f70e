#include "silo/dem/periodic.hpp"

#include <cmath>

#include "silo/core/validation.hpp"

namespace silo::dem {

bool PeriodicOptions::IsValid(std::string* error) const {
  static const char* const kName[3] = {"periodic.x.hi", "periodic.y.hi", "periodic.z.hi"};
  for (int d = 0; d < 3; ++d) {
    const PeriodicAxis& a = Axis(d);
    if (!a.enabled) continue;
    if (!Check(error, std::isfinite(a.lo) && std::isfinite(a.hi) && a.hi > a.lo, kName[d], a.hi,
               "must be finite and exceed lo [m]"))
      return false;
  }
  return true;
}

}  // namespace silo::dem
