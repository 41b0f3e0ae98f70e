// Issue 38: study inputs that were silently accepted and then ran or recorded something twice, or
// nothing at all, are refused with the file, line and key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "silo/core/error.hpp"
#include "silo/studies/study.hpp"

namespace silo::studies {
namespace {

namespace fs = std::filesystem;
const std::string kData = std::string(SILO_TEST_DATA_DIR) + "/hopper/";

std::string Write(const std::string& text) {
  const fs::path dir =
      fs::temp_directory_path() / ("silo_study_input_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path path = dir / "study.toml";
  std::ofstream(path, std::ios::trunc) << text;
  return path.string();
}

struct Bad {
  std::string body;  // after the scene and two cases "a" and "b"
  std::string key;
  std::string rule;  // part of the rule
};

TEST(StudyInput, DuplicatesNegativesAndEmptyNamesAreRefusedWithTheKey) {
  const std::string head = "scene = \"" + kData +
                           "tiny_cohesive.toml\"\n[[case]]\nname = \"a\"\n[[case]]\nname = "
                           "\"b\"\ncohesion_energy_density = 1000\n";
  const std::string shear = "[shear_test]\nscene = \"" + kData + "tiny_shear.toml\"\n";
  const std::vector<Bad> bad = {
      {"[bmin]\ncases = [\"a\", \"b\", \"a\"]\n", "bmin.cases", "listed twice"},
      {shear + "cases = [\"b\", \"b\"]\n", "shear_test.cases", "listed twice"},
      {shear + "cases = [\"b\"]\nseeds = [3, 4, 3]\n", "shear_test.seeds", "listed twice"},
      {"[[case]]\nname = \"c\"\npaper_cohesion_energy_density = -1\n",
       "case.paper_cohesion_energy_density", ">= 0"},
      {"[[case]]\nname = \"\"\n", "case.name", "must not be empty"},
  };
  for (const Bad& b : bad) {
    const std::string path = Write(head + b.body);
    try {
      ReadStudy(path);
      ADD_FAILURE() << b.body << ": accepted";
    } catch (const InputError& e) {
      EXPECT_NE(e.key().find(b.key.substr(b.key.find('.') + 1)), std::string::npos) << e.what();
      EXPECT_NE(e.rule().find(b.rule), std::string::npos) << e.what();
      EXPECT_EQ(e.where().file, path);
      EXPECT_GT(e.where().line, 0) << e.what();
    }
  }
  EXPECT_NO_THROW(ReadStudy(Write(head + "[bmin]\ncases = [\"a\", \"b\"]\n")));
}

}  // namespace
}  // namespace silo::studies
