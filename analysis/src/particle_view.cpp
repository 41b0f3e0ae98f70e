#include "silo/analysis/particle_view.hpp"

#include <string>

#include "silo/core/error.hpp"

namespace silo::analysis {

void ParticleView::Validate() const {
  const std::size_t n = radius.size();
  auto check = [n](std::size_t size, const char* name, bool optional) {
    if (size == n || (optional && size == 0)) return;
    throw Error(std::string("ParticleView: array '") + name + "' has " + std::to_string(size) +
                " entries for " + std::to_string(n) + " particles");
  };
  check(x.size(), "x", false);
  check(y.size(), "y", false);
  check(z.size(), "z", false);
  check(vx.size(), "vx", false);
  check(vy.size(), "vy", false);
  check(vz.size(), "vz", false);
  check(mass.size(), "mass", false);
  check(id.size(), "id", false);
  check(wx.size(), "wx", true);
  check(wy.size(), "wy", true);
  check(wz.size(), "wz", true);
  check(contacts.size(), "contacts", true);
}

}  // namespace silo::analysis
