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
      << "[[case]]\nname = \"k1\"\ncohesion_energy_density = 0.0\n"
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
  EXPECT_NE(html.find("0.075"), std::string::npos);   // the paper's value for k1, side by side
  EXPECT_NE(html.find("arched"), std::string::npos);  // the strong case arches, said in words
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
    drawn += dom.find("<path", at) != std::string::npos;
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
  static std::string Report(const std::vector<nlohmann::json>& bmin) {
    nlohmann::json study = study_;
    study["bmin"] = bmin;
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

// With the probability of arching: 4 seeds at each of 0.60, 0.65, ..., 0.80 (one undecided at
// 0.70) and a logistic curve with b50/b = 0.712, s = 0.05.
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
      outcomes.push_back({{"outlet_diameter", 0.006 * x},
                          {"outlet_over_b", x},
                          {"seed", seed},
                          {"outcome", undecided ? "undecided"
                                      : arched  ? "arched"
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
                       {"note", "profile likelihood, 2 (l_max - l) <= 2.706"},
                       {"curve", curve}};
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

TEST_F(StudyReportArching, SeedOffsetInTheMetadata) {
  study_["seed_offset"] = 16;
  const std::string html = Report({NewBmin("dry")});
  study_.erase("seed_offset");
  EXPECT_NE(html.find("<td>fill seed offset</td><td>16</td>"), std::string::npos);
}

}  // namespace
}  // namespace silo::reports
