#include "silo/core/input_table.hpp"

#include <gtest/gtest.h>

namespace silo {
namespace {

TEST(InputTable, ReadsValuesAndRejectsUnknownKeyWithLine) {
  const auto t = InputTable::ParseString(
      "a = 1.5\nb = 2\n[sub]\nname = \"x\"\ncohesion_energy_densty = 3\n", "scene.toml");
  EXPECT_DOUBLE_EQ(t.GetDouble("a", 0), 1.5);
  EXPECT_DOUBLE_EQ(t.GetDouble("b", 0), 2.0);  // integers are accepted as numbers
  const auto sub = t.RequireTable("sub");
  EXPECT_EQ(sub.GetString("name", ""), "x");
  try {
    t.RejectUnknownKeys();
    FAIL() << "unknown key accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, 5);
    EXPECT_EQ(e.key(), "sub.cohesion_energy_densty");
    EXPECT_NE(std::string(e.what()).find("scene.toml:5"), std::string::npos) << e.what();
  }
}

TEST(InputTable, WrongTypeNamesKeyLineAndValue) {
  const auto t = InputTable::ParseString("x = \"abc\"\n", "f.toml");
  try {
    t.GetDouble("x", 0);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, 1);
    EXPECT_EQ(e.key(), "x");
    EXPECT_EQ(e.value(), "\"abc\"");  // quoted exactly as written
  }
}

TEST(InputTable, SyntaxErrorHasLine) {
  try {
    InputTable::ParseString("a = 1\nb = = 2\n", "bad.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, 2);
  }
}

TEST(InputTable, ChoiceListsAlternatives) {
  const auto t = InputTable::ParseString("shape = \"cube\"\n", "f.toml");
  try {
    t.GetChoice("shape", {"cone", "wedge"}, "cone");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cone, wedge"), std::string::npos);
  }
}

TEST(InputTable, ArrayOfTablesTracksKeys) {
  const auto t = InputTable::ParseString("[[run]]\nk = 1\n[[run]]\nk = 2\nz = 1\n", "s.toml");
  auto runs = t.TableArray("run");
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[1].GetInt("k", 0), 2);
  EXPECT_EQ(runs[0].GetInt("k", 0), 1);
  EXPECT_THROW(t.RejectUnknownKeys(), InputError);  // run[1].z was never read
}

}  // namespace
}  // namespace silo

#include "silo/core/units.hpp"

namespace silo {
namespace {

TEST(Units, ParsesQuantitiesAndRejectsWrongDimensions) {
  const auto t = InputTable::ParseString(
      "b = \"20 mm\"\nE = \"3 GPa\"\neta = \"17.1 uPa s\"\nplain = 0.5\nbad = \"20 kg\"\n",
      "s.toml");
  EXPECT_DOUBLE_EQ(ReadQuantity(t, "b", Dimension::kLength, 0), 0.02);
  EXPECT_DOUBLE_EQ(ReadQuantity(t, "E", Dimension::kPressure, 0), 3e9);
  EXPECT_NEAR(ReadQuantity(t, "eta", Dimension::kViscosity, 0), 17.1e-6, 1e-18);
  EXPECT_DOUBLE_EQ(ReadQuantity(t, "plain", Dimension::kLength, 0), 0.5);
  EXPECT_DOUBLE_EQ(ReadQuantity(t, "absent", Dimension::kLength, 7), 7);
  try {
    ReadQuantity(t, "bad", Dimension::kLength, 0);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, 5);
    EXPECT_NE(e.rule().find("unit 'kg'"), std::string::npos) << e.what();
    EXPECT_NE(e.rule().find("mm"), std::string::npos);
  }
}

}  // namespace
}  // namespace silo

namespace silo {
namespace {

// Issue 38: an integer above 2^53 has no exact double; toml++ gives no value for it, and reading
// the empty optional was undefined behaviour (a wall test "at 7.5e+247 Pa", a field at t = 0).
TEST(InputTable, HugeIntegerInNumberArrayIsRefusedWithKey) {
  const auto t = InputTable::ParseString("stresses = [1000, 9007199254740993]\n", "cell.toml");
  try {
    t.GetDoubleArray("stresses");
    FAIL() << "an integer beyond 2^53 was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "stresses");
    EXPECT_EQ(e.where().line, 1);
    EXPECT_NE(std::string(e.what()).find("2^53"), std::string::npos) << e.what();
  }
  // 2^53 itself is exact, and so are negative integers down to -2^53.
  const auto ok = InputTable::ParseString("a = [9007199254740992, -9007199254740992]\n", "f.toml");
  EXPECT_EQ(ok.GetDoubleArray("a"), (std::vector<double>{9007199254740992.0, -9007199254740992.0}));
}

TEST(InputTable, HugeIntegerAsNumberIsRefusedWithKey) {
  const auto t = InputTable::ParseString("x = -9007199254740993\n", "f.toml");
  try {
    t.GetDouble("x", 0);
    FAIL() << "an integer beyond 2^53 was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "x");
    EXPECT_NE(std::string(e.what()).find("2^53"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace silo
