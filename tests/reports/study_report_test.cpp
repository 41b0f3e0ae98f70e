// The study report on a tiny real study: two cohesion levels of the small hopper.
#include "silo/reports/study_report.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "headless_chromium.hpp"
#include "silo/core/atomic_file.hpp"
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

}  // namespace
}  // namespace silo::reports
