// Validation of TOMAS parameters and of their input files: every bad value is named with its
// value and rule; unknown keys are rejected with the file and line.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include "silo/core/error.hpp"
#include "silo/core/input_table.hpp"
#include "silo/tomas/outflow_parameters.hpp"
#include "silo/tomas/outflow_parameters_io.hpp"

namespace silo::tomas {
namespace {

TEST(OutflowParameters, DefaultsAreValid) {
  std::string msg;
  EXPECT_TRUE(OutflowParameters{}.IsValid(&msg)) << msg;
}

struct BadCase {
  const char* field;
  std::function<void(OutflowParameters&)> spoil;
  const char* rule_fragment;
};

TEST(OutflowParameters, EveryInvalidFieldIsNamedWithValueAndRule) {
  const std::vector<BadCase> cases = {
      {"outlet_width", [](auto& p) { p.outlet_width = -0.01; }, "> 0"},
      {"outlet_width", [](auto& p) { p.outlet_width = std::nan(""); }, "> 0"},
      {"b_min", [](auto& p) { p.b_min = -1e-3; }, ">= 0"},
      {"hopper_half_angle", [](auto& p) { p.hopper_half_angle = 0; }, "(0, 90)"},
      {"hopper_half_angle", [](auto& p) { p.hopper_half_angle = 1.6; }, "(0, 90)"},
      {"slot_length", [](auto& p) { p.slot_length = 0; }, "> 0"},
      {"particle_diameter", [](auto& p) { p.particle_diameter = 0; }, "> 0"},
      {"particle_density", [](auto& p) { p.particle_density = -5; }, "> 0"},
      {"porosity", [](auto& p) { p.porosity = 1.0; }, "(0, 1)"},
      {"porosity", [](auto& p) { p.porosity = 0.0; }, "(0, 1)"},
      {"fluid_viscosity", [](auto& p) { p.fluid_viscosity = -1; }, ">= 0"},
      {"fluid_density", [](auto& p) { p.fluid_density = -1; }, ">= 0"},
      {"fluid_density", [](auto& p) { p.fluid_density = 2000; }, "sink"},
      {"pressure_gradient", [](auto& p) { p.pressure_gradient = INFINITY; }, "finite"},
      {"gravity", [](auto& p) { p.gravity = 0; }, "> 0"},
      {"ergun_linear", [](auto& p) { p.ergun_linear = -1; }, ">= 0"},
      {"ergun_quadratic", [](auto& p) { p.ergun_quadratic = -1; }, ">= 0"},
      {"drag_scale", [](auto& p) { p.drag_scale = -1; }, ">= 0"},
      {"t76", [](auto& p) { p.t76 = -0.1; }, "> 0"},
  };
  for (const BadCase& c : cases) {
    OutflowParameters p;
    c.spoil(p);
    std::string msg;
    EXPECT_FALSE(p.IsValid(&msg)) << c.field;
    EXPECT_EQ(msg.rfind(c.field, 0), 0u) << "message must start with the field: " << msg;
    EXPECT_NE(msg.find(" = "), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.rule_fragment), std::string::npos) << msg;
  }
}

TEST(OutflowParameters, BMinAboveBIsValid) {
  OutflowParameters p;
  p.b_min = 3 * p.outlet_width;
  std::string msg;
  EXPECT_TRUE(p.IsValid(&msg)) << "b_min >= b is a result (arching), not an error";
}

TEST(OutflowParametersIo, ReadsFileOverDefaults) {
  const auto t = InputTable::ParseString(
      "outlet_width = 0.03\nhalf_angle = 20\nshape = \"wedge\"\ndrag = \"kaskas\"\nt76 = 0.07\n",
      "hopper.toml");
  OutflowParameters p;
  ReadOutflowParameters(t, &p);
  EXPECT_DOUBLE_EQ(p.outlet_width, 0.03);
  EXPECT_NEAR(p.hopper_half_angle, 20 * 3.14159265358979 / 180, 1e-12);
  EXPECT_EQ(p.shape, HopperShape::kWedge);
  EXPECT_EQ(p.drag, DragLaw::kKaskas);
  EXPECT_DOUBLE_EQ(*p.t76, 0.07);
  EXPECT_DOUBLE_EQ(p.porosity, 0.40);  // untouched default
}

InputError ReadError(const std::string& text) {
  OutflowParameters p;
  try {
    ReadOutflowParameters(InputTable::ParseString(text, "hopper.toml"), &p);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return InputError({}, "", "", "");
}

TEST(OutflowParametersIo, UnknownKeyRejectedWithFileAndLine) {
  const InputError e = ReadError("outlet_width = 0.02\nporosty = 0.4\n");
  EXPECT_EQ(e.where().file, "hopper.toml");
  EXPECT_EQ(e.where().line, 2);
  EXPECT_EQ(e.key(), "porosty");
  EXPECT_NE(std::string(e.what()).find("unknown key"), std::string::npos);
}

TEST(OutflowParametersIo, OutOfRangeValuePointsAtItsLine) {
  InputError e = ReadError("outlet_width = 0.02\n\nporosity = 1.4\n");
  EXPECT_EQ(e.where().line, 3);
  EXPECT_EQ(e.key(), "porosity");
  EXPECT_EQ(e.value(), "1.4");
  EXPECT_NE(e.rule().find("(0, 1)"), std::string::npos);
  e = ReadError("half_angle = 95\n");
  EXPECT_EQ(e.key(), "half_angle");
  EXPECT_EQ(e.where().line, 1);
  e = ReadError("shape = \"cube\"\n");
  EXPECT_NE(e.rule().find("cone, wedge"), std::string::npos);
  e = ReadError("outlet_width = \"wide\"\n");
  EXPECT_NE(e.rule().find("number"), std::string::npos);
}

TEST(OutflowParametersIo, ReadsAFileFromDisk) {
  const auto path = std::filesystem::temp_directory_path() / "silo_tomas_params.toml";
  std::ofstream(path) << "b_min = 0.01\n";
  EXPECT_DOUBLE_EQ(ReadOutflowParametersFile(path.string()).b_min, 0.01);
  EXPECT_THROW(ReadOutflowParametersFile("/nonexistent/x.toml"), InputError);
}

}  // namespace
}  // namespace silo::tomas
