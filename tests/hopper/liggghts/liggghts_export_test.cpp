// The LIGGGHTS deck without LIGGGHTS: golden text of in.silo and run.sh for the shipped small
// scene, the STL meshes' geometry, the fill file, the refusal of features LIGGGHTS lacks.
// Refreshing the golden files after an intended change of the deck:
//   SILO_UPDATE_GOLDEN=1 build/bin/test_liggghts --gtest_filter='*Golden*'
// then review `git diff tests/data/liggghts` (the deck also changes when silo's fill or the
// time-step bound changes: the particle count, insertion top and dt are in it).
#include "silo/hopper/liggghts_export.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "silo/core/atomic_file.hpp"
#include "silo/core/error.hpp"
#include "silo/hopper/scene_io.hpp"

namespace silo::hopper {
namespace {

const std::string kScenes = std::string(SILO_SOURCE_DIR) + "/studies/scenes/";
const std::string kData = std::string(SILO_TEST_DATA_DIR) + "/liggghts/";

// The scene's source path is the shipped file; the golden text must not depend on where the
// checkout lives, so it is set to the path relative to the repository.
HopperScene SmallScene(const std::string& file) {
  HopperScene s = ReadScene(kScenes + file);
  return s;
}

std::string Relative(std::string text) {
  const std::string root = std::string(SILO_SOURCE_DIR) + "/";
  for (std::size_t p; (p = text.find(root)) != std::string::npos;) text.erase(p, root.size());
  return text;
}

void ExpectGolden(const std::string& actual, const std::string& golden_file) {
  const std::string path = kData + golden_file;
  if (std::getenv("SILO_UPDATE_GOLDEN")) WriteFileAtomically(path, actual);
  EXPECT_EQ(actual, ReadFile(path))
      << "deck text differs from " << path << " (see the header of this test)";
}

TEST(LiggghtsExport, GoldenDeckOfSmallFreeFlowing) {
  LiggghtsExportOptions o;
  o.facets = 24;
  const LiggghtsDeck deck = ExportLiggghtsDeck(SmallScene("small_free_flowing.toml"), o);
  EXPECT_EQ(deck.particles, 1500u);
  ExpectGolden(Relative(deck.File("in.silo")), "small_free_flowing.in.silo");
  ExpectGolden(deck.File("run.sh"), "small_free_flowing.run.sh");
}

TEST(LiggghtsExport, GoldenDeckOfSmallCohesive) {
  LiggghtsExportOptions o;
  o.facets = 24;
  const LiggghtsDeck deck = ExportLiggghtsDeck(SmallScene("small_cohesive.toml"), o);
  ExpectGolden(Relative(deck.File("in.silo")), "small_cohesive.in.silo");
}

TEST(LiggghtsExport, ConeMeshVerticesLieOnTheScenesCone) {
  LiggghtsExportOptions o;
  o.facets = 36;
  const HopperScene scene = SmallScene("small_free_flowing.toml");
  const LiggghtsDeck deck = ExportLiggghtsDeck(scene, o);
  std::istringstream stl(deck.File("cone.stl"));
  int vertices = 0, facets = 0;
  const double t = std::tan(scene.geometry.half_angle), r0 = scene.geometry.OutletRadius();
  for (std::string word; stl >> word;) {
    if (word == "facet") ++facets;
    if (word != "vertex") continue;
    double x, y, z;
    stl >> x >> y >> z;
    ++vertices;
    EXPECT_NEAR(std::hypot(x, y), r0 + z * t, 1e-12);
    EXPECT_TRUE(std::abs(z) < 1e-15 || std::abs(z - scene.geometry.cone_height) < 1e-15);
  }
  EXPECT_EQ(facets, 2 * 36);
  EXPECT_EQ(vertices, 3 * 2 * 36);
  // The plug is two triangles; the cylinder exists above the cone.
  EXPECT_NE(deck.File("plug.stl").find("endsolid plug"), std::string::npos);
  EXPECT_NE(deck.File("cylinder.stl").find("endsolid cylinder"), std::string::npos);
}

TEST(LiggghtsExport, RingsSplitTheSlantIntoNearSquareCells) {
  // r from 4 to 8 mm over 10 mm of height, 36 sectors: width at mid-height 2 pi 6 mm / 36 = 1.05
  // mm, slant 10.8 mm, so about 10 rings; every vertex on the frustum.
  const std::string stl = FrustumStl("f", 4e-3, 0.0, 8e-3, 10e-3, 36, 0);
  std::istringstream in(stl);
  int facets = 0;
  for (std::string word; in >> word;) {
    if (word == "facet") ++facets;
    if (word != "vertex") continue;
    double x, y, z;
    in >> x >> y >> z;
    EXPECT_NEAR(std::hypot(x, y), 4e-3 + 0.4 * z, 1e-12);
  }
  EXPECT_EQ(facets, 2 * 36 * 10);
  EXPECT_EQ(FrustumStl("f", 4e-3, 0.0, 8e-3, 10e-3, 36, 3),
            FrustumStl("f", 4e-3, 0.0, 8e-3, 10e-3, 36, 3));
}

TEST(LiggghtsExport, FillFileHoldsSilosParticles) {
  const LiggghtsDeck deck = ExportLiggghtsDeck(SmallScene("small_free_flowing.toml"), {});
  const std::string& data = deck.File("particles.data");
  EXPECT_NE(data.find("1500 atoms\n2 atom types\n"), std::string::npos);
  std::size_t lines = 0;
  for (char c : data.substr(data.find("Atoms\n\n") + 7)) lines += c == '\n';
  EXPECT_EQ(lines, 1500u);
}

TEST(LiggghtsExport, DragIsRefusedByNameUnlessAllowed) {
  HopperScene scene = SmallScene("small_free_flowing.toml");
  scene.drag = true;  // fluid.model = "air"
  try {
    ExportLiggghtsDeck(scene, {});
    FAIL() << "drag must be refused";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "fluid.model");
    EXPECT_NE(std::string(e.what()).find("--allow-missing drag"), std::string::npos) << e.what();
  }
  LiggghtsExportOptions o;
  o.allow_missing = {"drag"};
  const LiggghtsDeck deck = ExportLiggghtsDeck(scene, o);
  ASSERT_EQ(deck.missing.size(), 1u);
  EXPECT_NE(deck.File("in.silo").find("# NOT REPRESENTED (--allow-missing): drag"),
            std::string::npos);
  o.allow_missing = {"gravity"};
  EXPECT_THROW(ExportLiggghtsDeck(scene, o), InvalidParameters);
}

TEST(LiggghtsExport, ModelWordsFollowTheScene) {
  HopperScene scene = SmallScene("small_cohesive.toml");
  scene.cohesion_model = dem::CohesionChoice::kSjkr2;
  scene.rolling = dem::RollingChoice::kConstantTorque;
  scene.particle_particle.rolling_friction = 0.1;
  LiggghtsExportOptions o;
  o.contact_area = "projection";
  o.curvature_deg = 5;
  const std::string in = ExportLiggghtsDeck(scene, o).File("in.silo");
  EXPECT_NE(
      in.find(
          "pair_style gran model hertz tangential history cohesion sjkr2 rolling_friction cdt\n"),
      std::string::npos);
  EXPECT_NE(in.find("coefficientRollingFriction peratomtypepair 2 0.1 0 0 0"), std::string::npos);
  EXPECT_NE(in.find("mesh n_meshes 3 meshes cone cylinder plug contact_area projection"),
            std::string::npos);
  EXPECT_NE(in.find("fix cone all mesh/surface file cone.stl type 2 curvature 5"),
            std::string::npos);
  EXPECT_EQ(in.find("hard_particles"), std::string::npos);  // E = 10 MPa
  for (auto& m : scene.materials) m.youngs_modulus = 3e12;  // the paper's modulus as printed
  EXPECT_NE(ExportLiggghtsDeck(scene, {}).File("in.silo").find("hard_particles  yes"),
            std::string::npos);
  scene.fill.settle_with_cohesion = false;
  const std::string later = ExportLiggghtsDeck(scene, {}).File("in.silo");
  EXPECT_NE(later.find("cohesionEnergyDensity peratomtypepair 2 0 0 0 0"), std::string::npos);
  EXPECT_NE(
      later.find(
          "unfix m5\nfix m5 all property/global cohesionEnergyDensity peratomtypepair 2 300000"),
      std::string::npos);
}

TEST(LiggghtsExport, SlotHasPeriodicDepthAndStrips) {
  const std::string in = ExportLiggghtsDeck(SmallScene("small_slot.toml"), {}).File("in.silo");
  EXPECT_NE(in.find("boundary        f p f\n"), std::string::npos);
  EXPECT_NE(in.find("fix walls_slot all mesh/surface file slot_walls.stl type 2"),
            std::string::npos);
}

// Issue 38: a "constant" contact area that is not a finite area in (0, 1] m^2 was copied verbatim
// into in.silo; a modulus of 1e-300 wrote "timestep 1.4e148".
TEST(LiggghtsExport, ContactAreaAndTimeStepAreValidated) {
  for (const char* bad : {"constant nan", "constant abc", "constant -1", "constant 0",
                          "constant 1e300", "constant ", "abc", "-1"}) {
    LiggghtsExportOptions o;
    o.contact_area = bad;
    std::string message;
    EXPECT_FALSE(o.IsValid(&message)) << bad;
    EXPECT_NE(message.find("contact_area"), std::string::npos) << message;
  }
  LiggghtsExportOptions ok;
  ok.contact_area = "constant 1e-8";
  EXPECT_TRUE(ok.IsValid(nullptr));

  HopperScene scene = SmallScene("small_free_flowing.toml");
  for (dem::Material& m : scene.materials) m.youngs_modulus = 1e-300;
  try {
    ExportLiggghtsDeck(scene, {});
    FAIL() << "a time step of 1e148 s was exported";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "material.youngs_modulus");
    EXPECT_NE(std::string(e.what()).find("time step"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace silo::hopper
