// Shear-test files: TOML and CSV readers, units, and every malformed-input rule of issue 3.
#include <gtest/gtest.h>

#include <string>

#include "silo/core/error.hpp"
#include "silo/tomas/shear_test.hpp"
#include "silo/tomas/shear_test_evaluation.hpp"

namespace silo::tomas::jenike {
namespace {

const std::string kExamples = std::string(SILO_TEST_DATA_DIR) + "/jenike/";

std::string Level(const std::string& shear_sigma, const std::string& shear_tau,
                  const std::string& pre_sigma = "3.0", const std::string& pre_tau = "2.0") {
  return "[[level]]\npre_shear_sigma = " + pre_sigma + "\npre_shear_tau = " + pre_tau +
         "\nshear_sigma = [" + shear_sigma + "]\nshear_tau = [" + shear_tau + "]\n";
}

// Parses and expects an InputError whose message contains every fragment.
void ExpectInputError(const std::string& text, std::initializer_list<const char*> fragments) {
  try {
    ParseShearTestToml(text, "bad.toml");
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const InputError& e) {
    for (const char* f : fragments)
      EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what() << "\nmissing: " << f;
  }
}

TEST(ShearTestFile, ExampleTomlAndCsvAgree) {
  // The two test files (copies of the user examples) hold the same test; kPa is converted to Pa
  // exactly (factor 1000).
  const auto t = ReadShearTestFile(kExamples + "limestone.toml");
  const auto c = ReadShearTestFile(kExamples + "limestone.csv");
  ASSERT_EQ(t.levels.size(), 4u);
  ASSERT_EQ(c.levels.size(), 4u);
  EXPECT_EQ(t.wall.size(), 4u);
  EXPECT_EQ(c.wall.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_DOUBLE_EQ(t.levels[i].pre_shear.sigma, c.levels[i].pre_shear.sigma);
    EXPECT_DOUBLE_EQ(t.levels[i].pre_shear.tau, c.levels[i].pre_shear.tau);
    ASSERT_EQ(t.levels[i].shear.size(), c.levels[i].shear.size());
    for (std::size_t k = 0; k < t.levels[i].shear.size(); ++k)
      EXPECT_DOUBLE_EQ(t.levels[i].shear[k].tau, c.levels[i].shear[k].tau);
    EXPECT_EQ(*t.levels[i].bulk_density, *c.levels[i].bulk_density);
  }
  EXPECT_DOUBLE_EQ(t.levels[0].pre_shear.sigma, 400.0);  // 0.4 kPa
  // And they evaluate without error to a flow function, phi_e(sigma_1), rho_b and phi_x(sigma_w).
  const auto ev = EvaluateShearTest(t);
  ASSERT_TRUE(ev.flow_function && ev.bulk_density && ev.wall);
  EXPECT_TRUE(ev.wall->stress_dependent());
  EXPECT_FALSE(ev.phi_e.constant());
}

TEST(ShearTestFile, PascalAndKilopascalGiveTheSameStresses) {
  const auto kpa =
      ParseShearTestToml("stress_unit = \"kPa\"\n" + Level("0.5, 1.0", "0.8, 1.1"), "k.toml");
  const auto pa = ParseShearTestToml(
      "stress_unit = \"Pa\"\n" + Level("500, 1000", "800, 1100", "3000", "2000"), "p.toml");
  EXPECT_DOUBLE_EQ(kpa.levels[0].shear[1].sigma, pa.levels[0].shear[1].sigma);
  EXPECT_DOUBLE_EQ(kpa.levels[0].pre_shear.tau, pa.levels[0].pre_shear.tau);
}

TEST(ShearTestFile, UnitIsRequiredAndChecked) {
  ExpectInputError(Level("0.5, 1.0", "0.8, 1.1"), {"stress_unit", "required"});
  ExpectInputError("stress_unit = \"MPa\"\n" + Level("0.5, 1.0", "0.8, 1.1"),
                   {"bad.toml:1", "stress_unit", "MPa", "\"Pa\" or \"kPa\""});
}

TEST(ShearTestFile, UnknownKeyIsRejectedWithFileAndLine) {
  // "pre_shear_sigmaa" sits on line 3; a misspelt key must never be ignored.
  const std::string text =
      "stress_unit = \"kPa\"\n[[level]]\npre_shear_sigmaa = 3.0\n"
      "pre_shear_sigma = 3.0\npre_shear_tau = 2.0\nshear_sigma = [0.5, 1.0]\n"
      "shear_tau = [0.8, 1.1]\n";
  ExpectInputError(text, {"bad.toml:3", "pre_shear_sigmaa"});
}

TEST(ShearTestFile, OneShearPointIsRejected) {
  ExpectInputError("stress_unit = \"kPa\"\n" + Level("0.5", "0.8"),
                   {"bad.toml:", "shear", "1 point(s)", "at least 2"});
}

TEST(ShearTestFile, NonMonotonicNormalStressesAreRejected) {
  ExpectInputError("stress_unit = \"kPa\"\n" + Level("0.5, 1.5, 1.0", "0.8, 1.3, 1.1"),
                   {"bad.toml:", "shear[2].sigma", "increase strictly"});
}

TEST(ShearTestFile, NegativeStressesAreRejected) {
  ExpectInputError("stress_unit = \"kPa\"\n" + Level("-0.5, 1.0", "0.8, 1.1"),
                   {"shear[0].sigma", "-500", ">= 0"});
  ExpectInputError("stress_unit = \"kPa\"\n" + Level("0.5, 1.0", "0.8, -1.1"),
                   {"shear[1].tau", "-1100", "> 0"});
  ExpectInputError("stress_unit = \"kPa\"\n" + Level("0.5, 1.0", "0.8, 1.1", "3.0", "-2.0"),
                   {"pre_shear_tau", "> 0"});
}

TEST(ShearTestFile, PreShearBelowTheShearPointsIsRejected) {
  ExpectInputError(
      "stress_unit = \"kPa\"\n" + Level("0.5, 1.0, 2.0", "0.8, 1.1, 1.6", "1.5", "1.2"),
      {"bad.toml:", "pre_shear_sigma", "1500", "must exceed every shear point"});
}

TEST(ShearTestFile, MismatchedArraysAndWallPoints) {
  ExpectInputError("stress_unit = \"kPa\"\n" + Level("0.5, 1.0, 2.0", "0.8, 1.1"),
                   {"shear_tau", "as many entries"});
  ExpectInputError("stress_unit = \"kPa\"\n" + Level("0.5, 1.0", "0.8, 1.1") +
                       "[wall]\nsigma = [1.0, -2.0]\ntau = [0.4, 0.7]\n",
                   {"wall[1].sigma", "> 0"});
}

TEST(ShearTestFile, CsvRulesAndUnitRow) {
  const std::string header = "level,point,sigma,tau\n";
  // No unit row: never guessed.
  EXPECT_THROW(ParseShearTestCsv(header + "1,0,3,2\n1,1,0.5,0.8\n1,2,1,1.1\n", "a.csv"),
               InputError);
  // Pre-shear below the shear points, CSV flavour.
  try {
    ParseShearTestCsv(header + "-,-,kPa,kPa\n1,0,0.8,0.7\n1,1,0.5,0.8\n1,2,1,1.1\n", "b.csv");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("b.csv"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("pre-shear normal stress must exceed"), std::string::npos);
  }
  // Missing pre-shear row.
  EXPECT_THROW(ParseShearTestCsv(header + "-,-,kPa,kPa\n1,1,0.5,0.8\n1,2,1,1.1\n", "c.csv"),
               InputError);
  // Good file in Pa.
  const auto ok =
      ParseShearTestCsv(header + "-,-,Pa,Pa\n1,0,3000,2000\n1,1,500,800\n1,2,1000,1100\n", "d.csv");
  ASSERT_EQ(ok.levels.size(), 1u);
  EXPECT_DOUBLE_EQ(ok.levels[0].shear[1].tau, 1100.0);
}

TEST(ShearTestFile, UnknownExtensionIsRejected) {
  EXPECT_THROW(ReadShearTestFile(kExamples + "limestone.txt"), InputError);
}

}  // namespace
}  // namespace silo::tomas::jenike

namespace silo::tomas::jenike {
namespace {

TEST(ShearTestFile, FallingYieldLocusIsAnInputErrorWithTheLevel) {
  // Shear stresses that fall with normal stress give a negative slope: no yield locus. The error
  // must say where the level is (file:line), not only that a fit failed.
  const auto test = ParseShearTestToml(
      "stress_unit = \"kPa\"\n[[level]]\npre_shear_sigma = 3.0\npre_shear_tau = 0.5\n"
      "shear_sigma = [0.5, 1.0, 2.0]\nshear_tau = [1.2, 1.0, 0.8]\n",
      "fall.toml");
  try {
    EvaluateShearTest(test);
    ADD_FAILURE() << "accepted a falling locus";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fall.toml:2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("must rise with normal stress"), std::string::npos);
  }
}

}  // namespace
}  // namespace silo::tomas::jenike
