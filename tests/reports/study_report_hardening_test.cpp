// Issue 38: a damaged study.json is refused with its path and key (never a crash or nlohmann's
// raw text); a study without discharge gets a report; a copied study folder reports the copy.
// One real study of the tiny hopper (a few hundred grains, seconds) is run once per process; each
// test damages or moves a copy of its output folder.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "silo/core/atomic_file.hpp"
#include "silo/core/error.hpp"
#include "silo/reports/study_report.hpp"
#include "silo/studies/study.hpp"

namespace silo::reports {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class StudyReportHardening : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ =
        fs::temp_directory_path() / ("silo_study_report_hardening_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "study.toml")
        << "name = \"tiny\"\nscene = \"" << SILO_TEST_DATA_DIR
        << "/hopper/tiny_cohesive.toml\"\n[[case]]\nname = \"dry\"\n";
    studies::RunStudy(studies::ReadStudy((dir_ / "study.toml").string()), (dir_ / "out").string(),
                      false);
    study_ = json::parse(ReadFile((dir_ / "out/study.json").string()));
    // A "bmin" element as the report reads it, so that the bracket can be damaged.
    study_["bmin"] = json::array({json{{"name", "dry"},
                                       {"b_min_over_b", 0.7},
                                       {"bracket", {0.65, 0.75}},
                                       {"runs", json::array()},
                                       {"note", "bisection over 3 outlets"}}});
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  // A copy of the study folder with `study` as its study.json.
  static fs::path CopyWith(const json& study, const std::string& name) {
    const fs::path copy = dir_ / name;
    fs::remove_all(copy);
    fs::copy(dir_ / "out", copy, fs::copy_options::recursive);
    std::ofstream(copy / "study.json") << study.dump(1);
    return copy;
  }

  static inline fs::path dir_;
  static inline json study_;
};

TEST_F(StudyReportHardening, TheUndamagedCopyReports) {
  const fs::path copy = CopyWith(study_, "undamaged");
  EXPECT_NO_THROW(WriteStudyReport(copy.string(), (copy / "report.html").string()));
}

TEST_F(StudyReportHardening, DamagedStudyJsonNamesFileAndKey) {
  struct Damage {
    const char* key;  // as the message names it
    std::function<void(json&)> spoil;
  };
  const std::vector<Damage> damages = {
      {"bmin[0].bracket", [](json& s) { s["bmin"][0]["bracket"] = json::array(); }},  // segfaulted
      {"bmin[0].bracket", [](json& s) { s["bmin"][0]["bracket"] = {0.65}; }},
      {"bmin[0].bracket",
       [](json& s) {
         s["bmin"][0]["bracket"] = {nullptr, 0.75};
       }},
      {"bmin[0].b_min_over_b", [](json& s) { s["bmin"][0]["b_min_over_b"] = "x"; }},
      {"bmin", [](json& s) { s["bmin"] = 3; }},
      {"cases", [](json& s) { s.erase("cases"); }},
      {"cases[0].name", [](json& s) { s["cases"][0].erase("name"); }},
      {"cases[0].run_dir", [](json& s) { s["cases"][0]["run_dir"] = nullptr; }},
      {"cases[0].arched", [](json& s) { s["cases"][0]["arched"] = 1; }},
      {"cases[0].tomas_fit", [](json& s) { s["cases"][0]["tomas_fit"] = json::array(); }},
      {"cases[0].v_outlet_steady", [](json& s) { s["cases"][0]["v_outlet_steady"] = "fast"; }},
      {"scene", [](json& s) { s["scene"] = 7; }},
      {"dem_runs", [](json& s) { s["dem_runs"] = 1.5; }},
      {"(top level)", [](json& s) { s = json::array(); }},
  };
  for (const Damage& d : damages) {
    json study = study_;
    d.spoil(study);
    const fs::path copy = CopyWith(study, "damaged");
    try {
      WriteStudyReport(copy.string(), (copy / "report.html").string());
      ADD_FAILURE() << d.key << ": the damaged study.json was reported";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.key(), d.key) << what;
      EXPECT_NE(what.find((copy / "study.json").string()), std::string::npos) << what;
      EXPECT_EQ(what.find("json.exception"), std::string::npos) << what;
    }
  }
}

TEST_F(StudyReportHardening, TruncatedStudyJsonNamesTheFile) {
  const fs::path copy = CopyWith(study_, "truncated");
  const std::string text = ReadFile((copy / "study.json").string());
  std::ofstream(copy / "study.json", std::ios::trunc) << text.substr(0, text.size() / 2);
  try {
    WriteStudyReport(copy.string(), (copy / "report.html").string());
    FAIL() << "a truncated study.json was reported";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find((copy / "study.json").string()), std::string::npos) << what;
    EXPECT_NE(what.find("not valid JSON"), std::string::npos) << what;
    EXPECT_EQ(what.find("json.exception"), std::string::npos) << what;
  }
}

// A study whose cases all have discharge = false (only outlet reductions and shear tests, as
// studies/shear_speed_vs_error.toml) has no "cases": its report says there is no discharge.
TEST_F(StudyReportHardening, StudyWithoutDischargeGetsAReport) {
  json study = study_;
  study["cases"] = json::array();
  const fs::path copy = CopyWith(study, "no_discharge");
  ASSERT_NO_THROW(WriteStudyReport(copy.string(), (copy / "report.html").string()));
  const std::string html = ReadFile((copy / "report.html").string());
  EXPECT_NE(html.find("no discharged case"), std::string::npos);
  EXPECT_NE(html.find("Minimum outlet b_min/b (paper Table 2)"), std::string::npos);
  // Nothing at all to show: no outlet reduction either.
  study["bmin"] = json::array();
  const fs::path empty = CopyWith(study, "nothing");
  ASSERT_NO_THROW(WriteStudyReport(empty.string(), (empty / "report.html").string()));
  EXPECT_NE(ReadFile((empty / "report.html").string()).find("no Table 2"), std::string::npos);
}

// Issue 38 item 2: a copied study folder reports its own runs (the run reports land in the copy,
// never in the folder it was copied from), and a scene recorded relative to a folder above the
// study folder (where silo study ran) is found from wherever the report runs.
TEST_F(StudyReportHardening, ACopiedStudyFolderReportsTheCopy) {
  const json& c = study_.at("cases").at(0);
  const fs::path original_run = c.at("run_dir").get<std::string>();
  fs::remove(original_run / "report.html");
  const fs::path scenes = dir_ / "scenes";
  fs::create_directories(scenes);
  fs::copy_file(std::string(SILO_TEST_DATA_DIR) + "/hopper/tiny_cohesive.toml",
                scenes / "tiny_cohesive.toml", fs::copy_options::overwrite_existing);
  json study = study_;
  study["scene"] = "scenes/tiny_cohesive.toml";  // relative to dir_, not to the working folder
  const fs::path copy = CopyWith(study, "copied");
  ASSERT_FALSE(fs::exists(fs::current_path() / "scenes/tiny_cohesive.toml"));
  ASSERT_NO_THROW(WriteStudyReport(copy.string(), (copy / "report.html").string()));
  EXPECT_TRUE(fs::exists(copy / "runs" / original_run.filename() / "report.html"));
  EXPECT_FALSE(fs::exists(original_run / "report.html"))
      << "the copy's report wrote into " << original_run;
  const std::string html = ReadFile((copy / "report.html").string());
  EXPECT_NE(html.find("runs/" + original_run.filename().string() + "/report.html"),
            std::string::npos);
}

TEST_F(StudyReportHardening, AStudyJsonWithoutItsRunsNamesTheMissingFolder) {
  const fs::path alone = dir_ / "alone";
  fs::remove_all(alone);
  fs::create_directories(alone);
  std::ofstream(alone / "study.json") << study_.dump(1);
  try {
    WriteStudyReport(alone.string(), (alone / "report.html").string());
    FAIL() << "a study.json without its runs/ was reported (from the original's runs)";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "cases[0].run_dir") << e.what();
    EXPECT_NE(std::string(e.what()).find("runs/"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace silo::reports
