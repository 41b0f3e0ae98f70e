// Scene files: the shipped scenes parse; bad scenes give errors naming file, line, key and rule.
#include "silo/hopper/scene_io.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "silo/core/error.hpp"
#include "test_paths.hpp"

namespace silo::hopper {
namespace {

using testing::kScenes;

TEST(SceneIo, ShippedScenesParseAndValidate) {
  for (const auto& entry : std::filesystem::directory_iterator(kScenes)) {
    if (entry.path().extension() != ".toml") continue;
    // Shear-cell scenes (shear_*.toml) are their own format, read by shear_cell_io
    // (tests/hopper/shear_cell).
    if (entry.path().filename().string().rfind("shear_", 0) == 0) continue;
    EXPECT_NO_THROW(ReadScene(entry.path().string())) << entry.path();
  }
  const HopperScene s = ReadScene(kScenes + "small_free_flowing.toml");
  EXPECT_DOUBLE_EQ(s.geometry.outlet_diameter, 0.008);
  EXPECT_NEAR(s.geometry.half_angle, 20 * M_PI / 180, 1e-15);
  EXPECT_DOUBLE_EQ(s.particles.diameter_min, 1e-3);
  EXPECT_DOUBLE_EQ(s.materials[0].youngs_modulus, 1e7);
  EXPECT_EQ(s.fill.count, 1500u);
  EXPECT_DOUBLE_EQ(s.output.timeseries_interval, 2e-3);
}

TEST(SceneIo, PaperDefaultIsValid) {
  std::string msg;
  EXPECT_TRUE(PaperScene().IsValid(&msg)) << msg;
  EXPECT_NEAR(PaperScene().materials[0].poisson_ratio, 3000.0 / 2128.0 - 1.0, 1e-15);
}

const char* kMinimal = R"(name = "t"
[hopper]
outlet_diameter = "20 mm"
half_angle = 10
cone_height = 0.03
[particles]
diameter = 0.5e-3
material = "p"
[[material]]
name = "p"
youngs_modulus = "3 GPa"
shear_modulus = "1.064 GPa"
density = 1190
[[material]]
name = "wall"
youngs_modulus = 3e9
poisson_ratio = 0.3
density = 1190
[fill]
count = 100
)";

InputError ErrorOf(const std::string& text) {
  try {
    ReadScene(InputTable::ParseString(text, "bad.toml"));
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return InputError({}, "", "", "");
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return text.replace(pos, from.size(), to);
}

TEST(SceneIo, MinimalSceneAndShearModulus) {
  const HopperScene s = ReadScene(InputTable::ParseString(kMinimal, "min.toml"));
  EXPECT_NEAR(s.materials[0].poisson_ratio, 3.0 / 2.128 - 1.0, 1e-12);  // nu = E/2G - 1
  EXPECT_DOUBLE_EQ(s.geometry.outlet_diameter, 0.02);
}

TEST(SceneIo, UnknownKeyIsRejectedWithItsLine) {
  const InputError e =
      ErrorOf(Replace(kMinimal, "[fill]\n", "[fill]\ncohesion_energy_densty = 1e6\n"));
  EXPECT_EQ(e.key(), "fill.cohesion_energy_densty");
  EXPECT_EQ(e.where().line, 20);
  EXPECT_NE(std::string(e.what()).find("bad.toml:20"), std::string::npos) << e.what();
}

TEST(SceneIo, WrongUnitNamesTheAcceptedUnits) {
  const InputError e = ErrorOf(Replace(kMinimal, "\"20 mm\"", "\"20 kg\""));
  EXPECT_EQ(e.where().line, 3);
  EXPECT_NE(e.rule().find("unit 'kg'"), std::string::npos) << e.what();
  EXPECT_NE(e.rule().find("mm"), std::string::npos);
}

TEST(SceneIo, OutletWiderThanTheConeTopIsRejected) {
  const InputError e = ErrorOf(Replace(kMinimal, "cone_height = 0.03", "top_diameter = \"15 mm\""));
  EXPECT_EQ(e.key(), "hopper.top_diameter");
  EXPECT_NE(e.rule().find("cannot be wider"), std::string::npos) << e.what();
}

TEST(SceneIo, NegativeAngleAndOtherRangesAreRejected) {
  InputError e = ErrorOf(Replace(kMinimal, "half_angle = 10", "half_angle = -5"));
  EXPECT_EQ(e.key(), "hopper.half_angle");
  EXPECT_NE(e.rule().find("(0, 90)"), std::string::npos);
  e = ErrorOf(Replace(kMinimal, "youngs_modulus = 3e9\npoisson_ratio = 0.3",
                      "youngs_modulus = 3e9\npoisson_ratio = 0.5"));
  EXPECT_EQ(e.key(), "material[1].poisson_ratio");
  e = ErrorOf(Replace(kMinimal, "count = 100", "count = -3"));
  EXPECT_EQ(e.key(), "fill.count");
  e = ErrorOf(Replace(kMinimal, "material = \"p\"", "material = \"steel\""));
  EXPECT_NE(std::string(e.what()).find("particles.material"), std::string::npos) << e.what();
  e = ErrorOf(Replace(kMinimal, "[fill]\ncount = 100", "[fill]\ncount = 100\nheight = 0.01"));
  EXPECT_NE(std::string(e.what()).find("not both"), std::string::npos) << e.what();
}

// Slot scenes: outlet_width or outlet_diameter is b, depth is required and must hold the
// periodic box (3.75 largest diameters); a cone takes neither depth nor outlet_width. Each error
// names the file, the line and the key, and says the rule.
TEST(SceneIo, SlotSceneAndItsErrors) {
  const std::string slot =
      Replace(kMinimal, "[hopper]\noutlet_diameter = \"20 mm\"\n",
              "[hopper]\nshape = \"slot\"\noutlet_width = \"20 mm\"\ndepth = \"3 mm\"\n");
  const HopperScene s = ReadScene(InputTable::ParseString(slot, "slot.toml"));
  EXPECT_TRUE(s.geometry.IsSlot());
  EXPECT_DOUBLE_EQ(s.geometry.outlet_diameter, 0.02);
  EXPECT_DOUBLE_EQ(s.geometry.depth, 0.003);
  EXPECT_NE(DescribeScene(s).find("depth = 0.003"), std::string::npos);
  // outlet_diameter is accepted as the slot width too.
  EXPECT_DOUBLE_EQ(
      ReadScene(InputTable::ParseString(Replace(slot, "outlet_width", "outlet_diameter"), "s.toml"))
          .geometry.outlet_diameter,
      0.02);

  InputError e =
      ErrorOf(Replace(kMinimal, "cone_height = 0.03", "cone_height = 0.03\ndepth = \"6 mm\""));
  EXPECT_EQ(e.key(), "hopper.depth");
  EXPECT_EQ(e.where().line, 6);
  EXPECT_NE(e.rule().find("only for shape = \"slot\""), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("bad.toml:6"), std::string::npos) << e.what();

  e = ErrorOf(
      Replace(slot, "depth = \"3 mm\"", "depth = \"1.5 mm\""));  // d = 0.5 mm: needs 1.875 mm
  EXPECT_EQ(e.key(), "hopper.depth");
  EXPECT_EQ(e.where().line, 5);
  EXPECT_NE(e.rule().find("too small"), std::string::npos) << e.what();
  EXPECT_NE(e.rule().find("3.75"), std::string::npos) << e.what();
  EXPECT_NE(e.rule().find("0.001875"), std::string::npos) << e.what();

  e = ErrorOf(Replace(slot, "outlet_width = \"20 mm\"",
                      "outlet_width = \"20 mm\"\noutlet_diameter = \"20 mm\""));
  EXPECT_EQ(e.key(), "hopper.outlet_width");
  EXPECT_NE(e.rule().find("not both"), std::string::npos) << e.what();

  e = ErrorOf(Replace(slot, "depth = \"3 mm\"\n", ""));
  EXPECT_EQ(e.key(), "hopper.depth");
  EXPECT_NE(e.rule().find("required"), std::string::npos) << e.what();

  e = ErrorOf(Replace(kMinimal, "outlet_diameter = \"20 mm\"", "outlet_width = \"20 mm\""));
  EXPECT_EQ(e.key(), "hopper.outlet_width");
  EXPECT_NE(e.rule().find("only for shape"), std::string::npos) << e.what();

  e = ErrorOf(Replace(kMinimal, "[hopper]\n", "[hopper]\nshape = \"wedge\"\n"));
  EXPECT_EQ(e.key(), "hopper.shape");
}

}  // namespace
}  // namespace silo::hopper

#include "silo/hopper/scene_variants.hpp"

namespace silo::hopper {
namespace {

TEST(CohesionRunner, AppliesKAndSwitchesCohesionOn) {
  const HopperScene base = ReadScene(kScenes + "small_free_flowing.toml");
  ASSERT_EQ(base.cohesion_model, dem::CohesionChoice::kNone);
  const HopperScene s = WithCohesion(base, 2e4, true);
  EXPECT_EQ(s.cohesion_model, dem::CohesionChoice::kSjkr);
  EXPECT_DOUBLE_EQ(s.particle_particle.cohesion_energy_density, 2e4);
  EXPECT_DOUBLE_EQ(s.particle_wall.cohesion_energy_density, 2e4);
  EXPECT_NE(DescribeScene(s), DescribeScene(WithCohesion(base, 3e4, true)));  // distinct cache keys
  EXPECT_DOUBLE_EQ(WithCohesion(base, 2e4, false).particle_wall.cohesion_energy_density, 0.0);
}

}  // namespace
}  // namespace silo::hopper
