#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "particle_arrays.hpp"
#include "silo/analysis/vtk_writer.hpp"
#include "silo/core/atomic_file.hpp"
#include "silo/core/error.hpp"

namespace silo::analysis {
namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / "silo_analysis_test" / name).string();
}

TEST(Vtk, WritesParticlesSurfaceAndSeries) {
  testing::ParticleArrays p;
  p.Add(0, 0, 0, 1, 2, 3, 1e-3, 1e-6);
  p.Add(1e-3, 0, 0, 0, 0, -1, 2e-3, 2e-6);
  const std::string vtu = TempPath("p_0001.vtu");
  WriteParticlesVtu(vtu, p.View());
  const std::string text = ReadFile(vtu);
  EXPECT_NE(text.find("NumberOfPoints=\"2\""), std::string::npos);
  EXPECT_NE(text.find("Name=\"angular_velocity\""), std::string::npos);
  EXPECT_NE(text.find("Name=\"contacts\""), std::string::npos);
  EXPECT_NE(text.find("</VTKFile>"), std::string::npos);

  const std::string vtp = TempPath("hopper.vtp");
  WriteRevolvedSurfaceVtp(vtp, {{0.01, 0.0}, {0.05, 0.2}, {0.05, 0.3}}, 16);
  const std::string surface = ReadFile(vtp);
  EXPECT_NE(surface.find("NumberOfPoints=\"48\" NumberOfPolys=\"32\""), std::string::npos);
  EXPECT_THROW(WriteRevolvedSurfaceVtp(vtp, {{0.01, 0.0}}), Error);

  // A slot hopper: two walls of 3 points each, extruded over the depth: 2 x 6 points, 2 x 2 quads.
  const std::string slot = TempPath("slot.vtp");
  WriteExtrudedProfilesVtp(
      slot,
      {{{-4e-3, 0.0}, {-8e-3, 0.01}, {-8e-3, 0.02}}, {{4e-3, 0.0}, {8e-3, 0.01}, {8e-3, 0.02}}},
      0.0, 6e-3);
  const std::string walls = ReadFile(slot);
  EXPECT_NE(walls.find("NumberOfPoints=\"12\" NumberOfPolys=\"4\""), std::string::npos);
  EXPECT_NE(walls.find("0 1 4 3"), std::string::npos);   // first quad of the first wall
  EXPECT_NE(walls.find("6 7 10 9"), std::string::npos);  // first quad of the second wall
  EXPECT_NE(walls.find("-0.008 0.006 0.02"), std::string::npos);
  EXPECT_THROW(WriteExtrudedProfilesVtp(slot, {{{0.0, 0.0}, {1.0, 1.0}}}, 1.0, 1.0), Error);

  PvdSeries series(TempPath("particles.pvd"));
  series.Add(0.0, "p_0000.vtu");
  series.Add(0.01, "p_0001.vtu");
  const std::string pvd = ReadFile(TempPath("particles.pvd"));
  EXPECT_NE(pvd.find("timestep=\"0.01\" part=\"0\" file=\"p_0001.vtu\""), std::string::npos);
}

}  // namespace
}  // namespace silo::analysis
