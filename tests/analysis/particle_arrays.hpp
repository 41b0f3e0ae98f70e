// Test helper: owns particle arrays and hands out a ParticleView.
#pragma once

#include <cstdint>
#include <vector>

#include "silo/analysis/particle_view.hpp"

namespace silo::analysis::testing {

struct ParticleArrays {
  std::vector<double> x, y, z, vx, vy, vz, radius, mass, wx, wy, wz;
  std::vector<std::uint32_t> id, contacts;

  void Add(double px, double py, double pz, double ux, double uy, double uz, double r, double m) {
    x.push_back(px);
    y.push_back(py);
    z.push_back(pz);
    vx.push_back(ux);
    vy.push_back(uy);
    vz.push_back(uz);
    radius.push_back(r);
    mass.push_back(m);
    wx.push_back(0);
    wy.push_back(0);
    wz.push_back(0);
    id.push_back(static_cast<std::uint32_t>(id.size()));
    contacts.push_back(0);
  }
  ParticleView View() const {
    ParticleView v;
    v.x = x;
    v.y = y;
    v.z = z;
    v.vx = vx;
    v.vy = vy;
    v.vz = vz;
    v.radius = radius;
    v.mass = mass;
    v.id = id;
    v.wx = wx;
    v.wy = wy;
    v.wz = wz;
    v.contacts = contacts;
    return v;
  }
};

}  // namespace silo::analysis::testing
