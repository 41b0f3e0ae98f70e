// The report of one hopper run: a synthetic arched run (what is missing is said in words) and a
// real small discharge rendered in headless Chromium "as a person would see it".
#include "silo/reports/run_report.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>

#include "silo/core/atomic_file.hpp"
#include "silo/core/error.hpp"
#include "silo/hopper/hopper_run.hpp"
#include "silo/hopper/scene_io.hpp"

namespace silo::reports {
namespace {

namespace fs = std::filesystem;

const std::string kScene = std::string(SILO_SOURCE_DIR) + "/studies/scenes/small_free_flowing.toml";

/// A fresh empty temporary folder, removed at the end of the test.
class TempDir {
 public:
  explicit TempDir(const std::string& stem) {
    std::string pattern = (fs::temp_directory_path() / (stem + "-XXXXXX")).string();
    if (::mkdtemp(pattern.data()) == nullptr) throw Error("mkdtemp failed for " + pattern);
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

int CountOf(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

/// What a reader must never see: NaN, infinities, empty table cells.
void ExpectNoBadValues(const std::string& html) {
  const std::regex bad_word(R"(\b(nan|inf|infinity)\b)", std::regex::icase);
  std::smatch m;
  EXPECT_FALSE(std::regex_search(html, m, bad_word))
      << "found '" << m.str()
      << "' near: " << html.substr(m.position() > 80 ? m.position() - 80 : 0, 200);
  EXPECT_FALSE(std::regex_search(html, m, std::regex(R"(<td[^>]*>\s*</td>)")))
      << "empty table cell";
}

/// Every <svg> is inside a <figure> and has drawn paths.
void ExpectEveryFigureDrawn(const std::string& html, int min_figures) {
  const int figures = CountOf(html, "<figure>");
  EXPECT_GE(figures, min_figures);
  EXPECT_EQ(CountOf(html, "<svg"), figures);
  std::size_t at = 0;
  for (int i = 0; i < figures; ++i) {
    const std::size_t begin = html.find("<svg", at), end = html.find("</svg>", begin);
    ASSERT_NE(begin, std::string::npos);
    ASSERT_NE(end, std::string::npos);
    EXPECT_GE(CountOf(html.substr(begin, end - begin), "<path"), 5)
        << "figure " << i + 1 << " has no drawn paths";
    at = end;
  }
}

TEST(RunReport, RefusesAFolderWithoutSummary) {
  TempDir dir("silo-report-empty");
  try {
    WriteRunReport(dir.path().string(), dir / "report.html");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("summary.json"), std::string::npos) << e.what();
  }
}

TEST(RunReport, ArchedRunSaysInWordsWhatIsMissing) {
  TempDir dir("silo-report-arched");
  const hopper::HopperScene scene = hopper::ReadScene(kScene);
  const nlohmann::json summary = {{"scene", "arched_example"},
                                  {"scene_file", kScene},
                                  {"scene_echo", hopper::DescribeScene(scene)},
                                  {"arched", true},
                                  {"arched_at", 0.05},
                                  {"completed", true},
                                  {"end_reason", "no flow"},
                                  {"mass_flow_steady", 0.0},
                                  {"v_outlet_steady", 0.0},
                                  {"outlet_porosity", 0.45},
                                  {"t76_measured", 0.0},
                                  {"stationary_window", nlohmann::json::object()},
                                  {"particles", 1500},
                                  {"steps", 1000},
                                  {"wall_time_s", 1.5},
                                  {"particle_steps_per_second", 1e6},
                                  {"derived", {{"time_step", 4e-6}, {"rayleigh_time", 3e-5}}}};
  WriteFileAtomically(dir / "summary.json", summary.dump(2));
  std::string ts =
      "t,v_outlet,mass_flow,discharged_mass,particles_left,outlet_solid_fraction,v_mean_axial,"
      "particles_in_zone\n";
  for (int i = 1; i <= 40; ++i) {
    const double t = 0.002 * i, v = i < 10 ? 0.005 * i : 0.0;
    ts += std::to_string(t) + "," + std::to_string(v) + ",0,0,1500,0.6," + std::to_string(v / 3) +
          ",80\n";
  }
  WriteFileAtomically(dir / "timeseries.csv", ts);
  WriteRunReport(dir.path().string(), dir / "report.html");
  const std::string html = ReadFile(dir / "report.html");
  EXPECT_NE(html.find("No TOMAS fit: the run arched"), std::string::npos);
  EXPECT_NE(html.find("radial_profile.csv is missing"), std::string::npos);
  EXPECT_NE(html.find("no fields_t*.csv"), std::string::npos);
  EXPECT_NE(html.find("yes, no flow from t = 0.05 s"), std::string::npos);
  ExpectEveryFigureDrawn(html, 2);  // outlet velocity (DEM + predicted) and mass flow
  ExpectNoBadValues(html);
}

TEST(RunReport, MissingSceneFileAndWindowAreSaidInWords) {
  TempDir dir("silo-report-noscene");
  const nlohmann::json summary = {
      {"scene", "moved"},        {"scene_file", "no/such/scene.toml"},
      {"arched", false},         {"arched_at", nullptr},
      {"outlet_porosity", 0.0},  {"stationary_window", nlohmann::json::object()},
      {"t76_measured", nullptr}, {"particles", 10}};
  WriteFileAtomically(dir / "summary.json", summary.dump(2));
  WriteFileAtomically(dir / "radial_profile.csv", "r,v_axial,samples\n0.001,0,0\n0.002,0,0\n");
  WriteRunReport(dir.path().string(), dir / "report.html");
  const std::string html = ReadFile(dir / "report.html");
  EXPECT_NE(html.find("timeseries.csv is missing"), std::string::npos);
  EXPECT_NE(html.find("has no annulus with samples"), std::string::npos);
  EXPECT_NE(html.find("not measured (no stationary window)"), std::string::npos);
  EXPECT_NE(html.find("wall time</td><td>not recorded"), std::string::npos);
  EXPECT_EQ(CountOf(html, "<svg"), 0);
  ExpectNoBadValues(html);
}

/// Runs `command`; returns its exit status.
int Shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(RunReport, RealRunAsAPersonWouldSeeItInChromium) {
  ASSERT_EQ(Shell("command -v chromium >/dev/null 2>&1"), 0)
      << "chromium is not installed (Debian's chromium package; scripts/setup installs it)";
  TempDir dir("silo-report-run");
  // The shipped scene, cut to 0.1 s of discharge (a few seconds of wall time).
  std::string scene_text = ReadFile(kScene);
  scene_text =
      std::regex_replace(scene_text, std::regex(R"(\nmax_time = [^\n]*)"), "\nmax_time = 0.1");
  ASSERT_NE(scene_text.find("\nmax_time = 0.1"), std::string::npos);
  const std::string scene_path = dir / "small_free_flowing_0.1s.toml";
  WriteFileAtomically(scene_path, scene_text);
  hopper::RunOptions options;
  options.out_dir = dir / "run";
  options.progress = false;
  hopper::RunHopper(hopper::ReadScene(scene_path), options);

  const std::string html_path = dir / "run/report.html";
  WriteRunReport(options.out_dir, html_path);
  const std::string html = ReadFile(html_path);
  EXPECT_NE(html.find("TOMAS fitted"), std::string::npos) << "the fit is missing from the report";
  EXPECT_NE(html.find("TOMAS predicted"), std::string::npos);
  EXPECT_NE(html.find("Source: radial_profile.csv"), std::string::npos);
  EXPECT_NE(html.find("Source: fields_t0.0500.csv (r, z, porosity)"), std::string::npos);

  // Headless Chromium, no network, a fresh profile: the DOM as the browser built it, and a
  // screenshot.
  const std::string artefacts = SILO_TEST_BINARY_DIR;
  fs::create_directories(artefacts);
  const std::string flags =
      "--headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
      "--disable-background-networking --disable-component-update --disable-sync "
      "--disable-dev-shm-usage --user-data-dir=";
  const std::string dom_path = dir / "dom.html", screenshot = artefacts + "/report_screenshot.png";
  fs::remove(screenshot);
  ASSERT_EQ(Shell("timeout 60 chromium " + flags + (dir / "profile1") + " --dump-dom file://" +
                  html_path + " > " + dom_path + " 2> " + (dir / "chromium1.err")),
            0)
      << ReadFile(dir / "chromium1.err");
  ASSERT_EQ(Shell("timeout 60 chromium " + flags + (dir / "profile2") + " --screenshot=" +
                  screenshot + " --window-size=1200,3000 --hide-scrollbars file://" + html_path +
                  " > /dev/null 2> " + (dir / "chromium2.err")),
            0)
      << ReadFile(dir / "chromium2.err");
  fs::copy_file(html_path, artefacts + "/report_screenshot.html",
                fs::copy_options::overwrite_existing);

  const std::string dom = ReadFile(dom_path);
  EXPECT_NE(dom.find("<h1>Hopper discharge: small_free_flowing</h1>"), std::string::npos);
  // velocity, residuals, mass flow, radial profile, porosity and speed at t = 0.05 s
  ExpectEveryFigureDrawn(dom, 6);
  ExpectNoBadValues(dom);
  ASSERT_TRUE(fs::exists(screenshot));
  EXPECT_GT(fs::file_size(screenshot), 50'000u) << "the screenshot looks blank";
}

TEST(RunReport, SlotRunShowsTheProfileAcrossTheSlotAndPlaneFields) {
  TempDir dir("silo-report-slot");
  std::string scene_text =
      ReadFile(std::string(SILO_SOURCE_DIR) + "/studies/scenes/small_slot.toml");
  scene_text =
      std::regex_replace(scene_text, std::regex(R"(\nmax_time = [^\n]*)"), "\nmax_time = 0.08");
  ASSERT_NE(scene_text.find("\nmax_time = 0.08"), std::string::npos);
  const std::string scene_path = dir / "small_slot_0.08s.toml";
  WriteFileAtomically(scene_path, scene_text);
  hopper::RunOptions options;
  options.out_dir = dir / "run";
  options.progress = false;
  hopper::RunHopper(hopper::ReadScene(scene_path), options);
  ASSERT_TRUE(fs::exists(dir / "run/slot_profile.csv"));
  const std::string html_path = dir / "run/report.html";
  WriteRunReport(options.out_dir, html_path);
  const std::string html = ReadFile(html_path);
  EXPECT_NE(html.find("across the slot"), std::string::npos);
  EXPECT_NE(html.find("Source: slot_profile.csv (x, v_axial, samples)"), std::string::npos);
  EXPECT_NE(html.find("(x, z, porosity)"), std::string::npos);
  EXPECT_EQ(html.find("radial_profile.csv is missing"), std::string::npos);
  // velocity, residuals, mass flow, slot profile, porosity and speed
  ExpectEveryFigureDrawn(html, 6);
  ExpectNoBadValues(html);
}

}  // namespace
}  // namespace silo::reports
