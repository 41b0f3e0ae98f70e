// The study report on a tiny real study: two cohesion levels of the small hopper; and Table 2
// with the probability of arching (several fill seeds per outlet) on a one-case study of the tiny
// hopper whose study.json the tests extend by hand.
#include "silo/reports/study_report.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <vector>

#include "headless_chromium.hpp"
#include "silo/core/atomic_file.hpp"
#include "silo/reports/html_report.hpp"
#include "silo/studies/study.hpp"

namespace silo::reports {
namespace {

namespace fs = std::filesystem;

TEST(StudyReport, TwoCasesSideBySideWithTable2AndNoBadValues) {
  const fs::path dir = fs::temp_directory_path() / "silo_study_report_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string scene =
      std::string(SILO_SOURCE_DIR) + "/studies/scenes/small_free_flowing.toml";
  std::ofstream(dir / "study.toml")
      << "name = \"two\"\nscene = \"" << scene << "\"\n"
      << "[[case]]\nname = \"k1\"\ncohesion_energy_density = 0.0\npaper_b_min_over_b = 0.075\n"
      << "[[case]]\nname = \"strong\"\ncohesion_energy_density = 3e5\n"
      << "[shear_test]\nscene = \"" << SILO_SOURCE_DIR
      << "/tests/data/hopper/tiny_shear.toml\"\ncases = [\"strong\"]\n";
  const studies::Study study = studies::ReadStudy((dir / "study.toml").string());
  studies::RunStudy(study, (dir / "out").string(), false);
  WriteStudyReport((dir / "out").string(), (dir / "out/report.html").string());
  const std::string html = ReadFile((dir / "out/report.html").string());
  int svgs = 0;
  for (std::size_t at = html.find("<svg"); at != std::string::npos; at = html.find("<svg", at + 1))
    ++svgs;
  EXPECT_GE(svgs, 4);  // Figs. 4, 8, 7 and 1 (the radial profile needs a flowing case: k1 flows)
  EXPECT_NE(html.find("paper Table 2"), std::string::npos);
  EXPECT_NE(html.find("contact_curve.csv (cohesion, branch, overlap, normal_force)"),
            std::string::npos);
  // The paper's value in k1's own row of a table, and "arched" in the strong case's own row (a
  // row's cells only: [^<]* cannot leave a cell, so no match reaches into another row).
  const auto in_row = [&](const std::string& name, const std::string& cell) {
    return std::regex_search(
        html,
        std::regex("<tr><td>" + name + "</td>(?:<td>[^<]*</td>)*?<td>[^<]*" + cell + "[^<]*</td>"));
  };
  // the paper's value for k1 (its Table 2, found by the case's name and by the study's key) in
  // the last cell of k1's Table 2 row
  EXPECT_TRUE(std::regex_search(
      html, std::regex("<tr><td>k1</td>(?:<td>[^<]*</td>)*<td>0\\.075</td></tr>")));
  EXPECT_FALSE(in_row("strong", "0\\.075"));  // the strong case has no paper value
  EXPECT_TRUE(in_row("strong", "arched")) << "the strong case arches, said in words";
  EXPECT_FALSE(in_row("k1", "arched"));  // k1 flows
  std::smatch m;
  EXPECT_FALSE(
      std::regex_search(html, m, std::regex(R"(\b(nan|inf|infinity)\b)", std::regex::icase)))
      << m.str();
  EXPECT_FALSE(std::regex_search(html, m, std::regex(R"(<td[^>]*>\s*</td>)")));
  EXPECT_TRUE(fs::exists(dir / "out/runs")) << "runs folder";
  // The shear-test step: its section, Jenike in Table 2, and the plots of the test.
  EXPECT_NE(html.find("Virtual shear test and Jenike"), std::string::npos);
  EXPECT_NE(html.find("Yield loci and Mohr circles: strong"), std::string::npos);
  EXPECT_NE(html.find("Shear stress against displacement: strong"), std::string::npos);
  EXPECT_EQ(html.find("no shear-test data"), std::string::npos);
  // One fit rule (issue 15): the study's TOMAS fit of k1 is the one its run report shows.
  const auto j = nlohmann::json::parse(ReadFile((dir / "out/study.json").string()));
  for (const auto& c : j.at("cases")) {
    if (!c.at("tomas_fit").contains("t76")) continue;
    const std::string run_html = ReadFile(c.at("run_dir").get<std::string>() + "/report.html");
    const std::string t76 =
        fmt::format("<td>{:.4g}</td>", 1e3 * c.at("tomas_fit").at("t76").get<double>());
    const std::string b_min =
        fmt::format("<td>{:.4g}</td>", 1e3 * c.at("tomas_fit").at("b_min").get<double>());
    EXPECT_NE(run_html.find("<td>t76</td>" + t76), std::string::npos) << c.at("name") << " " << t76;
    EXPECT_NE(run_html.find("<td>b_min</td>" + b_min), std::string::npos)
        << c.at("name") << " " << b_min;
  }

  // As a person sees it: the DOM Chromium builds has every figure drawn and no bad value.
  ASSERT_EQ(testing::Shell("command -v chromium >/dev/null 2>&1"), 0)
      << "chromium is not installed";
  const std::string png = std::string(SILO_TEST_BINARY_DIR) + "/study_report_screenshot.png";
  fs::remove(png);
  ASSERT_EQ(testing::RenderInChromium((dir / "out/report.html").string(),
                                      (dir / "dom.html").string(), png, dir.string(), 4200),
            0);
  const std::string dom = ReadFile((dir / "dom.html").string());
  int drawn = 0;
  for (std::size_t at = dom.find("<svg"); at != std::string::npos; at = dom.find("<svg", at + 1))
    drawn += dom.find("<path", at) < dom.find("</svg>", at);  // a path inside this figure
  EXPECT_GE(drawn, 4);
  EXPECT_FALSE(
      std::regex_search(dom, m, std::regex(R"(\b(nan|inf|infinity)\b)", std::regex::icase)))
      << m.str();
  ASSERT_TRUE(fs::exists(png));
  EXPECT_GT(fs::file_size(png), 50'000u) << "the screenshot looks blank";
}

// A real one-case study of the tiny hopper (a few hundred grains, seconds), run once per process.
// The report reads only study.json and the run folders it names, so "bmin" elements written here
// test Table 2 and its figures without the outlet reduction behind them.
class StudyReportArching : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("silo_study_report_arching_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "study.toml")
        << "name = \"tiny\"\nscene = \"" << SILO_TEST_DATA_DIR
        << "/hopper/tiny_cohesive.toml\"\n[[case]]\nname = \"dry\"\n";
    studies::RunStudy(studies::ReadStudy((dir_ / "study.toml").string()), (dir_ / "out").string(),
                      false);
    study_ = nlohmann::json::parse(ReadFile((dir_ / "out/study.json").string()));
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  // The report of the study with `bmin` as its "bmin" array.
  // (A vector: a one-element braced list would make a json of the element, not an array.)
  // `scene`: another base scene (the material of each row's Bo_po), else the tiny hopper's.
  static std::string Report(const std::vector<nlohmann::json>& bmin,
                            const std::string& scene = "") {
    nlohmann::json study = study_;
    study["bmin"] = bmin;
    if (!scene.empty()) study["scene"] = scene;
    std::ofstream(dir_ / "out/study.json") << study.dump(1);
    WriteStudyReport((dir_ / "out").string(), (dir_ / "out/report.html").string());
    return ReadFile((dir_ / "out/report.html").string());
  }

  static inline fs::path dir_;
  static inline nlohmann::json study_;
};

// An element as written before several seeds per outlet: one run per outlet, a bisection bracket.
nlohmann::json OldBmin(const std::string& name) {
  using nlohmann::json;
  return {{"name", name},
          {"outlet_diameter", 0.006},
          {"b_min_over_b", 0.7},
          {"bracket", {0.65, 0.75}},
          {"note", "bisection over 3 outlets"},
          {"runs", json::array({{{"outlet_diameter", 0.0039}, {"arched", true}},
                                {{"outlet_diameter", 0.0045}, {"arched", false}},
                                {{"outlet_diameter", 0.0042}, {"arched", true}}})},
          {"non_monotone", false},
          {"cohesion_energy_density", 0.0},
          {"fill_height_factor", 1.5},
          {"scale", "log"},
          {"label", ""},
          {"group", ""},
          {"paper_b_min_over_b", 0.73}};
}

const char* kRule =
    "arched: mean axial velocity below 1 mm/s for 0.05 s; flowed: half the fill left; undecided "
    "at the cap 0.4 s: arched if less than 10 % of the fill left";

const char* kFitNote = "profile likelihood, 2 (l_max - l) <= 2.706";

// A "verdict_sensitivity" row as study.cpp writes it (CurveJson and the hold, window, undecided).
nlohmann::json SensitivityRow(double hold, double window, int undecided, double b50, double low,
                              double high, double b90, double b10) {
  return {{"no_flow_hold", hold},
          {"window", window},
          {"undecided", undecided},
          {"model", "logistic"},
          {"confidence", 0.9},
          {"fitted", true},
          {"separated", false},
          {"b50_over_b", b50},
          {"b50_interval", {low, high}},
          {"b10_over_b", b10},
          {"b90_over_b", b90},
          {"interval_open_low", false},
          {"interval_open_high", false},
          {"location", std::log(b50 * 0.006)},
          {"scale", 0.05},
          {"log_likelihood", -7.5},
          {"observations", 20},
          {"arches", 9},
          {"note", kFitNote}};
}

// With the probability of arching: 4 seeds at each of 0.60, 0.65, ..., 0.80 (one undecided at
// 0.70) and a logistic curve with b50/b = 0.712, s = 0.05. Runs made to max_time 0.15 s and, if
// undecided there, on to the cap 0.4 s: runs 7 (arched), 15, 19 (flowed) and 9 (still undecided)
// were undecided at max_time. The same runs judged with holds 0.02, 0.05 s and windows 0.15,
// 0.4 s; hold 0.05 s, window 0.4 s is the reduction's own rule (Table 2's b50). The element's
// "note" repeats the fit note, as new studies write it.
nlohmann::json NewBmin(const std::string& name) {
  using nlohmann::json;
  json bm = OldBmin(name);
  json curve = json::array(), outcomes = json::array();
  for (int i = 0; i <= 30; ++i) {
    const double x = 0.55 + 0.01 * i;
    curve.push_back({x, 1 / (1 + std::exp((std::log(x) - std::log(0.712)) / 0.05))});
  }
  for (int o = 0; o < 5; ++o)
    for (int seed = 0; seed < 4; ++seed) {
      const double x = 0.6 + 0.05 * o;
      const bool arched = x < 0.69 || (x < 0.72 && seed < 2);
      const bool undecided = o == 2 && seed == 1;
      outcomes.push_back(
          {{"outlet_diameter", 0.006 * x},
           {"outlet_over_b", x},
           {"seed", seed},
           {"outcome", undecided ? "undecided"
                       : arched  ? "arched"
                                 : "flowed"},
           {"outcome_at_max_time", undecided || (seed == 3 && o != 0 && o != 2) ? "undecided"
                                   : arched                                     ? "arched"
                                                                                : "flowed"},
           {"arched", arched},
           {"time", 0.155},
           {"grains", 812},
           {"run_dir", "runs/abc"}});
    }
  bm["probability"] = {{"model", "logistic"},
                       {"confidence", 0.9},
                       {"fitted", true},
                       {"separated", false},
                       {"b50_over_b", 0.712},
                       {"b50_interval", {0.69, 0.735}},
                       {"b10_over_b", 0.795},
                       {"b90_over_b", 0.638},
                       {"interval_open_low", false},
                       {"interval_open_high", false},
                       {"location", std::log(0.712 * 0.006)},
                       {"scale", 0.05},
                       {"note", kFitNote},
                       {"curve", curve}};
  bm["note"] = std::string(
                   "b50 0.004272 m [0.00414, 0.00441] (90 % interval), logistic model, 20 runs at "
                   "5 outlets: ") +
               kFitNote;
  bm["max_time"] = 0.15;
  bm["cap"] = 0.4;
  bm["verdict_sensitivity"] =
      json::array({SensitivityRow(0.02, 0.15, 2, 0.65, 0.62, 0.68, 0.57, 0.74),
                   SensitivityRow(0.02, 0.4, 0, 0.7, 0.68, 0.725, 0.62, 0.79),
                   SensitivityRow(0.05, 0.15, 4, 0.69, 0.66, 0.72, 0.61, 0.78),
                   SensitivityRow(0.05, 0.4, 1, 0.712, 0.69, 0.735, 0.638, 0.795)});
  bm["verdict_rule"] = kRule;
  bm["seeds_per_outlet"] = {{"min", 4}, {"max", 8}};
  bm["outcomes"] = outcomes;
  bm["dem_runs"] = 20;
  bm["particle_steps"] = 3.1e9;
  return bm;
}

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

void ExpectNoBadValues(const std::string& html) {
  std::smatch m;
  EXPECT_FALSE(
      std::regex_search(html, m, std::regex(R"(\b(nan|inf|infinity)\b)", std::regex::icase)))
      << m.str();
  EXPECT_FALSE(std::regex_search(html, m, std::regex(R"(<td[^>]*>\s*</td>)")));
}

TEST_F(StudyReportArching, ProbabilityColumnsNotesAndOnePlotPerFittedCase) {
  nlohmann::json gap = NewBmin("gap");  // separated, its interval open at the smallest outlet
  gap["probability"]["separated"] = true;
  gap["probability"]["interval_open_low"] = true;
  gap["probability"]["b50_interval"] = {0.7, 0.735};
  gap.erase("seeds_per_outlet");            // the seeds counted from the outcomes instead
  nlohmann::json stuck = NewBmin("stuck");  // every run arched: nothing fitted
  for (auto& o : stuck["outcomes"]) {
    o["outcome"] = "arched";
    o["arched"] = true;
  }
  stuck["probability"] = {
      {"model", "logistic"}, {"confidence", 0.9},
      {"fitted", false},     {"note", "every run arched: b50 lies above the outlets tested"},
      {"b50_over_b", 0},     {"curve", nlohmann::json::array()}};
  const std::string html = Report({NewBmin("dry"), gap, stuck});
  EXPECT_NE(html.find("<th>outlets bracket</th><th>b50/b [90 % interval]</th><th>b90-b10</th>"
                      "<th>seeds per outlet</th><th>DEM runs</th>"),
            std::string::npos);
  // DEM runs from the outcomes (20), not the "runs" array (3); the paper's 0.73 beside it.
  EXPECT_NE(html.find("<td>[0.65, 0.75]</td><td>0.712 [0.690, 0.735]</td><td>0.638–0.795</td>"
                      "<td>4-8</td><td>20</td>"),
            std::string::npos);
  EXPECT_NE(html.find("<td>0.712 [≤0.700, 0.735] (gap)</td><td>0.638–0.795</td><td>4</td>"),
            std::string::npos);
  EXPECT_NE(html.find("<td>every run arched: b50/b above 0.800</td><td>-</td><td>4-8</td>"),
            std::string::npos);
  EXPECT_EQ(Count(html, EscapeHtml(kRule)), 1) << "one rule for all cases is printed once";
  EXPECT_NE(html.find("dry (logistic, 90 % interval; 20 runs, 3.1e+09 particle-steps): profile "
                      "likelihood"),
            std::string::npos);
  // A figure for each fitted case (dry, gap), none for stuck; the outcomes, the undecided run and
  // the paper's value in the legend.
  EXPECT_EQ(Count(html, "Probability that case "), 2);
  EXPECT_NE(html.find("Probability that case dry&#39;s outlet arches"), std::string::npos);
  EXPECT_EQ(html.find("Probability that case stuck"), std::string::npos);
  EXPECT_GE(Count(html, "undecided at the cap (placed by the rule)"), 2);
  EXPECT_GE(Count(html, "fitted logistic curve"), 2);
  EXPECT_GE(Count(html, "paper b_min/b = 0.73"), 2);
  ExpectNoBadValues(html);
}

// scripts/demo --full writes the b/d = 40 floor into DIR/floor_b40/: its case joins Table 2 with
// its own group and the paper's k1, k2 named beside it; without the folder it is absent.
TEST_F(StudyReportArching, TheB40FloorJoinsTable2WhenItsFolderIsThere) {
  const fs::path floor = dir_ / "out/floor_b40";
  fs::create_directories(floor);
  nlohmann::json companion = study_;
  companion["bmin"] = std::vector<nlohmann::json>{NewBmin("floor_b40")};
  std::ofstream(floor / "study.json") << companion.dump(1);
  const std::string with = Report({NewBmin("dry")});
  EXPECT_NE(with.find("floor at b/d = 40"), std::string::npos);
  EXPECT_NE(with.find("k1 and k2, 0.075 and 0.080"), std::string::npos);  // ' is escaped
  fs::remove_all(floor);
  const std::string without = Report({NewBmin("dry")});
  EXPECT_EQ(without.find("floor at b/d = 40"), std::string::npos);
}

// A shear_speed_vs_error row with one quantity (sigma_c at 50 Pa).
nlohmann::json SpeedRow(const std::string& setting, double steps, double mean, double difference,
                        bool within) {
  return {{"case", "k3"},
          {"setting", setting},
          {"inertial_number", setting == "slow" ? 1e-3 : 1e-2},
          {"cell_width_diameters", 8},
          {"seeds", 3},
          {"particle_steps", steps},
          {"wall_seconds", steps * 1e-7},
          {"quantities",
           {{{"name", "sigma_c at 50 Pa"},
             {"unit", "Pa"},
             {"n", 3},
             {"mean", mean},
             {"sd", 0.5},
             {"reference_n", 3},
             {"reference_mean", 47.0},
             {"reference_sd", 0.5},
             {"difference", difference},
             {"scatter", 0.5},
             {"within_seed_scatter", within}}}},
          {"comparable", within}};
}

// scripts/demo --full writes the shear tester's speed-vs-error study into
// DIR/shear_speed_vs_error/: its table per case (cost against the reference, mean +- sd with the
// difference, a cross outside the scatter) and the recommendation join the report.
TEST_F(StudyReportArching, TheShearSpeedVsErrorTableJoinsWhenItsFolderIsThere) {
  const fs::path sve = dir_ / "out/shear_speed_vs_error";
  fs::create_directories(sve);
  nlohmann::json companion = study_;
  companion["shear_speed_vs_error"] = {
      {"reference", "slow"},
      {"rule", "within the seed scatter: |difference| <= pooled sd"},
      {"rows", {SpeedRow("slow", 4e9, 47.0, 0.0, true), SpeedRow("fast", 1e9, 52.0, 5.0, false)}},
      {"recommended", "slow"},
      {"recommendation", "no setting cheaper than the reference slow qualifies"}};
  std::ofstream(sve / "study.json") << companion.dump(1);
  const std::string with = Report({NewBmin("dry")});
  EXPECT_NE(with.find("Shear tester: speed against error"), std::string::npos);
  EXPECT_NE(with.find("no setting cheaper than the reference slow qualifies"), std::string::npos);
  // the fast row: a quarter of the reference's cost, outside the scatter, not comparable
  const std::regex fast(
      "<tr><td>fast</td><td>0.01</td><td>8</td><td>3</td><td>1e\\+09</td>"
      "<td>0.25</td><td>[^<]*</td><td>52 \\+- 0.5 \\(\\+5\\) x</td>"
      "<td>no</td></tr>");
  EXPECT_TRUE(std::regex_search(with, fast))
      << with.substr(std::min(with.size(), with.find("<tr><td>fast</td>")), 300);
  const std::regex slow(
      "<tr><td>slow</td>(?:<td>[^<]*</td>){6}<td>47 \\+- 0.5 \\(\\+0\\)</td>"
      "<td>yes</td></tr>");
  EXPECT_TRUE(std::regex_search(with, slow))
      << with.substr(std::min(with.size(), with.find("<tr><td>slow</td>")), 300);
  ExpectNoBadValues(with);
  // A damaged companion is named, not reported as the study's own file.
  std::ofstream(sve / "study.json") << "{\"shear_speed_vs_error\": {\"reference\": 1";
  try {
    Report({NewBmin("dry")});
    ADD_FAILURE() << "a truncated shear_speed_vs_error/study.json was reported";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("shear_speed_vs_error/study.json"), std::string::npos)
        << e.what();
  }
  fs::remove_all(sve);
  const std::string without = Report({NewBmin("dry")});
  EXPECT_EQ(without.find("Shear tester: speed against error"), std::string::npos);
}

// A row of paper.toml's Table 2: its group, label, k used and the paper's k and b_min/b.
nlohmann::json Table1Row(const std::string& name, const std::string& group,
                         const std::string& label, double k, double paper_k, double paper) {
  nlohmann::json bm = NewBmin(name);
  bm["group"] = group;
  bm["label"] = label;
  bm["cohesion_energy_density"] = k;
  if (paper_k > 0) bm["paper_cohesion_energy_density"] = paper_k;
  bm["paper_b_min_over_b"] = paper;
  return bm;
}

// The Bo_po cell (the fifth) of the Table 2 row whose case cell is `name`; NaN if there is none.
double BondCellOf(const std::string& html, const std::string& name) {
  std::smatch m;
  const std::regex row("<tr><td>" + name + "</td>(?:<td>[^<]*</td>){3}<td>([^<]*)</td>");
  return std::regex_search(html, m, row) ? std::stod(m[1].str()) : std::nan("");
}

// Issue 40: each level of Table 2 is named for what it is (as printed, 3 GPa rescaled,
// calibrated, scaled from calibrated), with the pull-off Bond number of its k and material. The
// oracle is models.md section 8's table (Bo_po of Table 1 read as 3000 GPa and as 3 GPa, d =
// 0.5 mm); the rescaled rows run on the demo's material (d = 1 mm, E = 5 MPa), whose rescaling
// keeps the 3 GPa reading's Bo_po.
TEST_F(StudyReportArching, Table2SaysWhatEachReadingOfTable1IsWithItsBondNumber) {
  const std::string demo = std::string(SILO_SOURCE_DIR) + "/studies/scenes/paper_demo.toml";
  const std::string html = Report(
      {Table1Row("floor", "floor", "the geometric limit", 0, -1, -1),
       Table1Row("k1_literal", "literal", "Table 1 at 3 GPa, rescaled", 3.54e3, 0.2e6, 0.075),
       Table1Row("k1", "scaled", "k3 x 0.2/3.3", 6.909e3, 0.2e6, 0.075),
       Table1Row("k2", "scaled", "k3 x 1/3.3", 3.455e4, 1.0e6, 0.080),
       Table1Row("k3_literal", "literal", "Table 1 at 3 GPa, rescaled", 5.84e4, 3.3e6, 0.73),
       Table1Row("k3", "calibrated", "half the fills arch at 0.73 b", 1.14e5, 3.3e6, 0.73)},
      demo);
  // The labels: what each level is, in its "reading of Table 1" cell.
  EXPECT_NE(html.find("<tr><td>floor</td><td>no cohesion (the geometric floor): the geometric "
                      "limit</td>"),
            std::string::npos);
  for (const char* level : {"k1", "k2", "k3"})
    EXPECT_EQ(Count(html, std::string("<tr><td>") + level +
                              " as printed</td><td>Table 1 as printed (E = 3000 GPa)</td>"),
              1)
        << level << ": one as-printed row per Table 1 level";
  EXPECT_NE(html.find("<tr><td>k1_literal</td><td>Table 1 at 3 GPa, rescaled</td>"),
            std::string::npos);
  EXPECT_NE(html.find("<tr><td>k3_literal</td><td>Table 1 at 3 GPa, rescaled</td>"),
            std::string::npos);
  EXPECT_NE(html.find("<tr><td>k1</td><td>scaled from calibrated k3 by Table 1&#39;s ratios: "
                      "k3 x 0.2/3.3</td>"),
            std::string::npos);
  EXPECT_NE(html.find("<tr><td>k3</td><td>calibrated: half the fills arch at 0.73 b</td>"),
            std::string::npos);
  EXPECT_EQ(Count(html, "<td>calibrated"), 1) << "k1, k2 are scaled, not calibrated";
  // The as-printed row leads its level: k1 as printed, then k1_literal, then k1.
  EXPECT_LT(html.find("<td>k1 as printed</td>"), html.find("<td>k1_literal</td>"));
  EXPECT_LT(html.find("<td>k3 as printed</td>"), html.find("<td>k3_literal</td>"));
  // k3's agreement with the paper is by construction, said beside the number and under the table.
  EXPECT_NE(html.find("<td>0.73 (its calibration target)</td></tr>"), std::string::npos);
  EXPECT_EQ(Count(html, "(its calibration target)"), 1);
  EXPECT_NE(html.find("meets the paper&#39;s value by construction"), std::string::npos);
  // Bo_po against models.md section 8 (one significant digit there).
  struct Bond {
    const char* row;
    double models_md;
  };
  for (const Bond& b :
       {Bond{"k1 as printed", 7e-9}, Bond{"k2 as printed", 9e-7}, Bond{"k3 as printed", 3e-5},
        Bond{"k1_literal", 0.007}, Bond{"k3_literal", 31}}) {
    SCOPED_TRACE(b.row);
    const double bond = BondCellOf(html, b.row);
    EXPECT_GT(bond, 0.85 * b.models_md);
    EXPECT_LT(bond, 1.15 * b.models_md);
  }
  EXPECT_EQ(BondCellOf(html, "floor"), 0.0);
  // Bo_po grows as k^3: k2 (scaled) over k1 (scaled) is (1/0.2)^3 = 125 on the same material.
  EXPECT_NEAR(BondCellOf(html, "k2") / BondCellOf(html, "k1"), 125, 125 * 0.02);
  // The DEM / predicted ratio says at which d it stands and that it is not the paper's statement.
  EXPECT_NE(html.find("at this study&#39;s particle diameter d = 1 mm"), std::string::npos);
  EXPECT_NE(html.find("It is not a measurement of the paper&#39;s statement"), std::string::npos);
  ExpectNoBadValues(html);
}

TEST_F(StudyReportArching, OlderStudyJsonShowsDashesInTheNewColumns) {
  const nlohmann::json offset = study_.value("seed_offset", nlohmann::json());
  study_.erase("seed_offset");  // as written before replicate fills
  const std::string html = Report({OldBmin("dry")});
  if (!offset.is_null()) study_["seed_offset"] = offset;
  EXPECT_NE(html.find("<th>bracket</th><th>b50/b [interval]</th>"), std::string::npos);
  EXPECT_EQ(html.find("outlets bracket"), std::string::npos);
  EXPECT_NE(html.find("<td>[0.65, 0.75]</td><td>-</td><td>-</td><td>-</td><td>3</td>"),
            std::string::npos);
  EXPECT_NE(html.find("How each bracket was found: dry: bisection over 3 outlets."),
            std::string::npos);
  EXPECT_EQ(html.find("Probability that case"), std::string::npos);
  EXPECT_EQ(html.find("How each run was judged"), std::string::npos);
  EXPECT_EQ(html.find("fill seed offset"), std::string::npos);
  ExpectNoBadValues(html);
}

TEST_F(StudyReportArching, MalformedProbabilityIsSaidInWordsNotACrash) {
  struct Bad {
    const char* what;
    void (*spoil)(nlohmann::json&);
    const char* message;  // as the note shows it (HTML-escaped)
  };
  const Bad bad[] = {
      {"one-element interval", [](nlohmann::json& b) { b["probability"]["b50_interval"] = {0.69}; },
       "&quot;b50_interval&quot; is [0.69], not a pair of numbers [low, high]"},
      {"b50 outside its interval",
       [](nlohmann::json& b) {
         b["probability"]["b50_interval"] = {0.72, 0.735};
       },
       "[0.72, 0.735] does not hold b50_over_b = 0.712"},
      {"unknown model", [](nlohmann::json& b) { b["probability"]["model"] = "weibull"; },
       "is &quot;weibull&quot;, not logistic, probit or rate"},
      {"a curve point above 1", [](nlohmann::json& b) { b["probability"]["curve"][3][1] = 1.5; },
       "&quot;curve&quot;[3] = [0.58, 1.5] is not a positive b&#39;/b with P(arch) in [0, 1]"},
      {"a decided outcome against its verdict",
       [](nlohmann::json& b) { b["outcomes"][0]["arched"] = false; },
       "&quot;outcomes&quot;[0]: outcome &quot;arched&quot; but &quot;arched&quot; is false"},
      {"fitted missing", [](nlohmann::json& b) { b["probability"].erase("fitted"); },
       "&quot;probability&quot; has no &quot;fitted&quot;"},
  };
  for (const Bad& b : bad) {
    SCOPED_TRACE(b.what);
    nlohmann::json spoiled = NewBmin("dry");
    b.spoil(spoiled);
    std::string html;
    ASSERT_NO_THROW(html = Report({spoiled, NewBmin("fine")}));
    EXPECT_NE(html.find("<td>could not be shown (see below)</td>"), std::string::npos);
    EXPECT_NE(html.find("The arching probability of case dry could not be shown: study.json bmin "
                        "&#39;dry&#39;"),
              std::string::npos);
    EXPECT_NE(html.find(b.message), std::string::npos);
    // The other case is still shown, with its figure.
    EXPECT_NE(html.find("<td>0.712 [0.690, 0.735]</td>"), std::string::npos);
    EXPECT_EQ(Count(html, "Probability that case "), 1);
    ExpectNoBadValues(html);
  }
}

// The rule's row of the sensitivity table, as the report writes it.
std::string RuleRowHtml(const std::string& name) {
  return "<td>" + name +
         " (the reduction&#39;s rule)</td><td>0.05</td><td>0.4</td><td>1 of 20</td><td>0.712 "
         "[0.690, 0.735]</td><td>0.638–0.795</td>";
}

TEST_F(StudyReportArching, VerdictSensitivityTableAndWhatTheCapChanged) {
  // k3: the brief's example, 4 runs undecided at max_time that all decided by the cap.
  nlohmann::json k3 = NewBmin("k3");
  for (int i = 0; i < 20; ++i) {
    auto& o = k3["outcomes"][i];
    if (i == 9) o["outcome"] = "arched";  // arched: true already
    o["outcome_at_max_time"] = i == 0 || i == 1 || i == 9 || i == 19 ? "undecided" : o["outcome"];
  }
  // settled: every run decided by max_time; one row of it not fitted (no run arched).
  nlohmann::json settled = NewBmin("settled");
  settled["outcomes"][9]["outcome"] = "arched";
  for (auto& o : settled["outcomes"]) o["outcome_at_max_time"] = o["outcome"];
  settled["verdict_sensitivity"][0] = {{"no_flow_hold", 0.02},   {"window", 0.15},
                                       {"undecided", 2},         {"model", "logistic"},
                                       {"confidence", 0.9},      {"fitted", false},
                                       {"observations", 20},     {"arches", 0},
                                       {"b50_over_b", 0},        {"b50_interval", {0, 0}},
                                       {"note", "no run arched"}};
  const std::string html = Report({NewBmin("dry"), k3, settled, OldBmin("old")});
  EXPECT_NE(html.find("How b50 moves with the no-flow hold and the observation window"),
            std::string::npos);
  EXPECT_NE(html.find("<th>case</th><th>hold [s]</th><th>window [s]</th><th>runs undecided at "
                      "that window</th><th>b50/b [90 % interval]</th><th>b90-b10</th>"),
            std::string::npos);
  // Every row, in study.json's order; only the rule's row is marked, once per case.
  EXPECT_NE(html.find("<tr><td>dry</td><td>0.02</td><td>0.15</td><td>2 of 20</td><td>0.650 "
                      "[0.620, 0.680]</td><td>0.570–0.740</td></tr>"),
            std::string::npos);
  EXPECT_NE(html.find("<tr><td>dry</td><td>0.02</td><td>0.4</td><td>0 of 20</td><td>0.700 "
                      "[0.680, 0.725]</td><td>0.620–0.790</td></tr>"),
            std::string::npos);
  EXPECT_NE(html.find("<tr><td>dry</td><td>0.05</td><td>0.15</td><td>4 of 20</td><td>0.690 "
                      "[0.660, 0.720]</td><td>0.610–0.780</td></tr>"),
            std::string::npos);
  EXPECT_NE(html.find("<tr>" + RuleRowHtml("dry") + "</tr>"), std::string::npos);
  EXPECT_NE(html.find(RuleRowHtml("k3")), std::string::npos);
  EXPECT_NE(html.find(RuleRowHtml("settled")), std::string::npos);
  EXPECT_EQ(Count(html, " (the reduction&#39;s rule)</td>"), 3);
  EXPECT_NE(html.find("<tr><td>settled</td><td>0.02</td><td>0.15</td><td>2 of 20</td><td>no run "
                      "arched</td><td>-</td></tr>"),
            std::string::npos);
  EXPECT_EQ(Count(html, "<td>old"), 1) << "an older element: its Table 2 row, no sensitivity row";
  // What running on to the cap changed, one sentence per case with outcome_at_max_time.
  EXPECT_NE(html.find("dry: of 20 runs, 4 were undecided at 0.15 s; continued to 0.4 s, 1 of "
                      "them arched, 2 flowed and 1 was still undecided (placed by the verdict "
                      "rule). "),
            std::string::npos);
  EXPECT_NE(html.find("k3: of 20 runs, 4 were undecided at 0.15 s; continued to 0.4 s, 3 of them "
                      "arched and 1 flowed. "),
            std::string::npos);
  EXPECT_NE(html.find("settled: of 20 runs, none was undecided at 0.15 s. "), std::string::npos);
  EXPECT_EQ(html.find("old: of"), std::string::npos);
  // The fit note once (the probability paragraph), not again as the element's "note"; the older
  // element keeps its bracket sentence.
  EXPECT_EQ(Count(html, "dry (logistic, 90 % interval; 20 runs, 3.1e+09 particle-steps): " +
                            EscapeHtml(kFitNote)),
            1);
  EXPECT_EQ(Count(html, "5 outlets: " + EscapeHtml(kFitNote)), 0);
  EXPECT_NE(html.find("How each bracket was found: old: bisection over 3 outlets."),
            std::string::npos);
  EXPECT_EQ(html.find("How each bracket was found: dry"), std::string::npos);
  ExpectNoBadValues(html);
}

TEST_F(StudyReportArching, OnlyNewStudiesHaveTheSensitivityTable) {
  const std::string html = Report({OldBmin("dry")});
  EXPECT_EQ(html.find("How b50 moves"), std::string::npos);
  EXPECT_EQ(html.find("What running on from max_time"), std::string::npos);
  nlohmann::json quiet = NewBmin("dry");  // replicate fills without the replay keys
  quiet.erase("verdict_sensitivity");
  for (auto& o : quiet["outcomes"]) o.erase("outcome_at_max_time");
  const std::string newer = Report({quiet});
  EXPECT_EQ(newer.find("How b50 moves"), std::string::npos);
  EXPECT_EQ(newer.find("What running on from max_time"), std::string::npos);
  EXPECT_EQ(Count(newer, EscapeHtml(kFitNote)), 1);
  ExpectNoBadValues(newer);
}

TEST_F(StudyReportArching, MalformedSensitivityIsSaidInWordsNotACrash) {
  struct Bad {
    const char* what;
    void (*spoil)(nlohmann::json&);
    const char* message;  // as the note shows it (HTML-escaped)
    const char* cells;    // the spoiled row's cells, "" when the table has no such row
  };
  const Bad bad[] = {
      {"a row that is not an object", [](nlohmann::json& b) { b["verdict_sensitivity"][1] = 3; },
       "Row 1 of case dry&#39;s verdict sensitivity could not be shown: study.json bmin "
       "&#39;dry&#39; &quot;verdict_sensitivity&quot;[1] is 3, not an object",
       "<td>dry</td><td>-</td><td>-</td><td>-</td><td>could not be shown (see below)</td>"},
      {"no window", [](nlohmann::json& b) { b["verdict_sensitivity"][2].erase("window"); },
       "&quot;verdict_sensitivity&quot;[2] has no &quot;window&quot;",
       "<td>dry</td><td>0.05</td><td>-</td><td>-</td><td>could not be shown (see below)</td>"},
      {"negative undecided",
       [](nlohmann::json& b) { b["verdict_sensitivity"][0]["undecided"] = -1; },
       "&quot;verdict_sensitivity&quot;[0] &quot;undecided&quot; is -1, not a whole number &gt;= 0",
       "<td>dry</td><td>0.02</td><td>0.15</td><td>-</td><td>could not be shown (see below)</td>"},
      {"b50 outside its interval",
       [](nlohmann::json& b) {
         b["verdict_sensitivity"][3]["b50_interval"] = {0.72, 0.735};
       },
       "&quot;verdict_sensitivity&quot;[3] &quot;b50_interval&quot; [0.72, 0.735] does not hold "
       "b50_over_b = 0.712",
       "<td>dry</td><td>0.05</td><td>0.4</td><td>-</td><td>could not be shown (see below)</td>"},
      {"a window not longer than the hold",
       [](nlohmann::json& b) { b["verdict_sensitivity"][0]["window"] = 0.01; },
       "[0]: window 0.01 s is not longer than the hold 0.02 s",
       "<td>dry</td><td>0.02</td><td>0.01</td><td>-</td><td>could not be shown (see below)</td>"},
      {"not a list", [](nlohmann::json& b) { b["verdict_sensitivity"] = "oops"; },
       "The verdict sensitivity of case dry could not be shown: study.json bmin &#39;dry&#39; "
       "&quot;verdict_sensitivity&quot; is &quot;oops&quot;, not a list",
       ""},
      {"max_time not a number", [](nlohmann::json& b) { b["max_time"] = "long"; },
       "The run length of case dry could not be shown: study.json bmin &#39;dry&#39; "
       "&quot;max_time&quot; is &quot;long&quot;, not a finite number",
       ""},
      {"an unknown outcome at max_time",
       [](nlohmann::json& b) { b["outcomes"][4]["outcome_at_max_time"] = "stuck"; },
       "&quot;outcomes&quot;[4] &quot;outcome_at_max_time&quot; is &quot;stuck&quot;, not "
       "arched, flowed or undecided",
       ""},
  };
  for (const Bad& b : bad) {
    SCOPED_TRACE(b.what);
    nlohmann::json spoiled = NewBmin("dry");
    b.spoil(spoiled);
    std::string html;
    ASSERT_NO_THROW(html = Report({spoiled, NewBmin("fine")}));
    EXPECT_NE(html.find(b.message), std::string::npos);
    if (*b.cells) {
      EXPECT_NE(html.find(b.cells), std::string::npos);
    }
    // The other case's rows and sentence are still shown.
    EXPECT_NE(html.find(RuleRowHtml("fine")), std::string::npos);
    EXPECT_NE(html.find("fine: of 20 runs, 4 were undecided at 0.15 s"), std::string::npos);
    ExpectNoBadValues(html);
  }
  // A malformed max_time spoils only the words of the sentence, not its counts.
  nlohmann::json long_run = NewBmin("dry");
  long_run["max_time"] = "long";
  const std::string html = Report({long_run});
  EXPECT_NE(html.find("dry: of 20 runs, 4 were undecided at max_time; continued to 0.4 s"),
            std::string::npos);
  EXPECT_NE(html.find(RuleRowHtml("dry")), std::string::npos);
}

TEST_F(StudyReportArching, SeedOffsetInTheMetadata) {
  study_["seed_offset"] = 16;
  const std::string html = Report({NewBmin("dry")});
  study_.erase("seed_offset");
  EXPECT_NE(html.find("<td>fill seed offset</td><td>16</td>"), std::string::npos);
}

}  // namespace
}  // namespace silo::reports
