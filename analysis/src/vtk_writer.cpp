#include "silo/analysis/vtk_writer.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <functional>
#include <numbers>

#include "silo/core/atomic_file.hpp"
#include "silo/core/error.hpp"

namespace silo::analysis {

namespace {

void AppendArray(std::string& out, const char* name, int components, std::size_t n,
                 const std::function<double(std::size_t, int)>& value,
                 const char* type = "Float64") {
  out += fmt::format(
      "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"ascii\">\n",
      type, name, components);
  for (std::size_t i = 0; i < n; ++i) {
    out += "         ";
    for (int c = 0; c < components; ++c) out += fmt::format(" {:.10g}", value(i, c));
    out += '\n';
  }
  out += "        </DataArray>\n";
}

// A VTK PolyData file of quadrilaterals: the points (x, y, z) [m] and each quad's four point
// indices, written as ASCII (the hopper walls of both surface writers below).
void WriteQuadMeshVtp(const std::string& path, const std::vector<std::array<double, 3>>& points,
                      const std::vector<std::array<std::size_t, 4>>& quads) {
  std::string out =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" "
      "byte_order=\"LittleEndian\">\n";
  out += fmt::format("  <PolyData>\n    <Piece NumberOfPoints=\"{}\" NumberOfPolys=\"{}\">\n",
                     points.size(), quads.size());
  out +=
      "      <Points>\n        <DataArray type=\"Float64\" NumberOfComponents=\"3\" "
      "format=\"ascii\">\n";
  for (const auto& [x, y, z] : points)
    out += fmt::format("          {:.10g} {:.10g} {:.10g}\n", x, y, z);
  out += "        </DataArray>\n      </Points>\n      <Polys>\n";
  out += "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (const auto& [a, b, c, d] : quads) out += fmt::format("          {} {} {} {}\n", a, b, c, d);
  out +=
      "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" "
      "format=\"ascii\">\n";
  for (std::size_t q = 0; q < quads.size(); ++q) out += fmt::format(" {}", 4 * (q + 1));
  out += "\n        </DataArray>\n      </Polys>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
  WriteFileAtomically(path, out);
}

}  // namespace

void WriteParticlesVtu(const std::string& path, const ParticleView& p) {
  p.Validate();
  const std::size_t n = p.size();
  std::string out;
  out.reserve(n * 160 + 1024);
  out +=
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
      "byte_order=\"LittleEndian\">\n";
  out += fmt::format(
      "  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", n, n);
  out += "      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
  AppendArray(out, "radius", 1, n, [&](std::size_t i, int) { return p.radius[i]; });
  AppendArray(out, "velocity", 3, n, [&](std::size_t i, int c) {
    return c == 0 ? p.vx[i] : c == 1 ? p.vy[i] : p.vz[i];
  });
  if (!p.wx.empty())
    AppendArray(out, "angular_velocity", 3, n, [&](std::size_t i, int c) {
      return c == 0 ? p.wx[i] : c == 1 ? p.wy[i] : p.wz[i];
    });
  if (!p.contacts.empty())
    AppendArray(
        out, "contacts", 1, n, [&](std::size_t i, int) { return double(p.contacts[i]); }, "Int32");
  AppendArray(
      out, "id", 1, n, [&](std::size_t i, int) { return double(p.id[i]); }, "Int64");
  AppendArray(out, "mass", 1, n, [&](std::size_t i, int) { return p.mass[i]; });
  out += "      </PointData>\n      <Points>\n";
  AppendArray(out, "points", 3, n, [&](std::size_t i, int c) {
    return c == 0 ? p.x[i] : c == 1 ? p.y[i] : p.z[i];
  });
  out += "      </Points>\n      <Cells>\n";
  out += "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) out += fmt::format(" {}", i);
  out +=
      "\n        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" "
      "format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) out += fmt::format(" {}", i + 1);
  out +=
      "\n        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"types\" "
      "format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) out += " 1";  // VTK_VERTEX
  out +=
      "\n        </DataArray>\n      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
  WriteFileAtomically(path, out);
}

void WriteRevolvedSurfaceVtp(const std::string& path,
                             const std::vector<std::pair<double, double>>& profile, int segments) {
  if (profile.size() < 2)
    throw Error("WriteRevolvedSurfaceVtp: the profile needs at least 2 points");
  if (segments < 3) throw Error("WriteRevolvedSurfaceVtp: segments must be >= 3");
  for (const auto& [r, z] : profile)
    if (!(r >= 0) || !std::isfinite(z)) throw Error("WriteRevolvedSurfaceVtp: bad profile point");
  const std::size_t rings = profile.size();
  std::vector<std::array<double, 3>> points;
  for (const auto& [r, z] : profile)
    for (int s = 0; s < segments; ++s) {
      const double a = 2.0 * std::numbers::pi * s / segments;
      points.push_back({r * std::cos(a), r * std::sin(a), z});
    }
  std::vector<std::array<std::size_t, 4>> quads;
  for (std::size_t k = 0; k + 1 < rings; ++k)
    for (int s = 0; s < segments; ++s) {
      const std::size_t a = k * segments + s, b = k * segments + (s + 1) % segments;
      quads.push_back({a, b, b + segments, a + segments});
    }
  WriteQuadMeshVtp(path, points, quads);
}

void WriteExtrudedProfilesVtp(const std::string& path,
                              const std::vector<std::vector<std::pair<double, double>>>& profiles,
                              double y_lo, double y_hi) {
  if (!(y_hi > y_lo) || !std::isfinite(y_lo) || !std::isfinite(y_hi))
    throw Error("WriteExtrudedProfilesVtp: need finite y_lo < y_hi");
  for (const auto& profile : profiles) {
    if (profile.size() < 2)
      throw Error("WriteExtrudedProfilesVtp: each profile needs at least 2 points");
    for (const auto& [x, z] : profile)
      if (!std::isfinite(x) || !std::isfinite(z))
        throw Error("WriteExtrudedProfilesVtp: bad profile point");
  }
  // Per profile: its points at y_lo, then the same at y_hi.
  std::vector<std::array<double, 3>> points;
  std::vector<std::array<std::size_t, 4>> quads;
  for (const auto& profile : profiles) {
    const std::size_t base = points.size(), m = profile.size();
    for (double y : {y_lo, y_hi})
      for (const auto& [x, z] : profile) points.push_back({x, y, z});
    for (std::size_t k = 0; k + 1 < m; ++k)
      quads.push_back({base + k, base + k + 1, base + m + k + 1, base + m + k});
  }
  WriteQuadMeshVtp(path, points, quads);
}

void PvdSeries::Add(double time, const std::string& relative_file) {
  entries_.emplace_back(time, relative_file);
  std::string out =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\">\n  <Collection>\n";
  for (const auto& [t, file] : entries_)
    out += fmt::format("    <DataSet timestep=\"{:.10g}\" part=\"0\" file=\"{}\"/>\n", t, file);
  out += "  </Collection>\n</VTKFile>\n";
  WriteFileAtomically(path_, out);
}

}  // namespace silo::analysis
