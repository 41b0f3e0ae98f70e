#include "shear_test_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <utility>
#include <vector>

#include "report_json.hpp"
#include "silo/core/atomic_file.hpp"
#include "silo/core/csv.hpp"
#include "silo/reports/svg_plot.hpp"

namespace silo::reports {

namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

const char* kHues[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};

std::string Num(double v, int digits = 3) { return fmt::format("{:.{}g}", v, digits); }
std::string Num(const json& v, int digits = 3) {
  return v.is_number() ? Num(v.get<double>(), digits) : "-";
}

std::string Label(const json& t, bool with_seed) {
  const std::string name = t.at("name").get<std::string>();
  return with_seed ? fmt::format("{} seed {}", name, t.at("seed").get<std::uint64_t>()) : name;
}

bool SeveralSeeds(const json& tests) {
  for (const json& a : tests)
    for (const json& b : tests)
      if (a.at("name") == b.at("name") && a.at("seed") != b.at("seed")) return true;
  return false;
}

// One test's b_min/b, or its verdict.
std::string BminOf(const json& t) {
  if (t.contains("jenike_error")) return "shear data refused";
  const std::string verdict = t.at("verdict").get<std::string>();
  if (verdict == "free-flowing") return "0 (free-flowing)";
  if (!t.at("b_min_over_b").is_number()) return verdict;
  return Num(t.at("b_min_over_b")) + (t.at("extrapolated").get<bool>() ? " (extrapolated)" : "");
}

// Shear stress against displacement of one test's phases whose curve file starts with `prefix`
// ("level1_", ..., "wall"): one plot per consolidation level keeps each readable.
Plot CurvesPlot(const json& t, const std::string& label, const std::string& prefix,
                const std::string& what) {
  Plot p{"Shear stress against displacement: " + label + ", " + what,
         "shear displacement [mm]",
         "tau [Pa]",
         {},
         std::nullopt};
  const std::string curves = t.at("dir").get<std::string>() + "/curves";
  if (!fs::exists(curves)) return p;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(curves))
    if (e.path().extension() == ".csv" && e.path().stem().string().starts_with(prefix))
      files.push_back(e.path());
  std::sort(files.begin(), files.end());
  int hue = 0;
  for (const fs::path& f : files) {
    const CsvTable c = CsvTable::Read(f.string());
    if (c.rows.empty()) continue;
    Series s{f.stem().string(),     c.ColumnValues("displacement"),
             c.ColumnValues("tau"), SeriesStyle::kLines,
             kHues[hue++ % 6],      false};
    for (double& x : s.x) x *= 1e3;
    p.series.push_back(s);
  }
  return p;
}

// The measured points, the linear yield locus and the two Mohr circles of every level.
Plot YieldLociPlot(const json& t, const std::string& label) {
  Plot p{"Yield loci and Mohr circles: " + label, "sigma [Pa]", "tau [Pa]", {}, std::nullopt};
  int hue = 0;
  for (const json& l : t.at("levels")) {
    const std::string h = kHues[hue % 6];
    const std::string lv = fmt::format("level {}", ++hue);
    Series points{fmt::format("{} (sigma_pre {:.0f} Pa)", lv, l.at("sigma_pre").get<double>()),
                  {l.at("sigma_pre").get<double>()},
                  {l.at("tau_pre").get<double>()},
                  SeriesStyle::kPoints,
                  h,
                  false};
    double top = l.value("sigma_1", l.at("sigma_pre").get<double>());
    for (const json& q : l.at("failure")) {
      points.x.push_back(q[0].get<double>());
      points.y.push_back(q[1].get<double>());
    }
    if (!l.contains("sigma_1")) {  // the chain refused this test's points: the points only
      p.series.push_back(points);
      continue;
    }
    const double tan_phi = std::tan(l.at("phi_lin_deg").get<double>() * std::numbers::pi / 180);
    const double tau_c = l.at("tau_c").get<double>();
    // One legend entry per level (the points); the locus and circles share its colour (caption).
    Series locus{"", {}, {}, SeriesStyle::kLines, h, false};
    Series steady{"", {}, {}, SeriesStyle::kLines, h, true};
    const double s1 = l.at("sigma_1").get<double>(), s2 = l.at("sigma_2").get<double>();
    const double sc = l.at("sigma_c").get<double>();
    for (int i = 0; i <= 20; ++i) {
      const double s = top * i / 20;
      locus.x.push_back(s);
      locus.y.push_back(tau_c + tan_phi * s);
    }
    for (int i = 0; i <= 90;
         ++i) {  // upper halves: the steady-state circle, then the unconfined one
      const double a = std::numbers::pi * i / 90;
      steady.x.push_back(0.5 * (s1 + s2) + 0.5 * (s1 - s2) * std::cos(a));
      steady.y.push_back(0.5 * (s1 - s2) * std::sin(a));
    }
    p.series.push_back(points);
    p.series.push_back(locus);
    p.series.push_back(steady);
    if (sc > 0) {
      Series unconfined{"", {}, {}, SeriesStyle::kLines, h, true};
      for (int i = 0; i <= 90; ++i) {
        const double a = std::numbers::pi * i / 90;
        unconfined.x.push_back(0.5 * sc + 0.5 * sc * std::cos(a));
        unconfined.y.push_back(0.5 * sc * std::sin(a));
      }
      p.series.push_back(unconfined);
    }
  }
  return p;
}

// The setting whose tests stand for the study in Table 2 and the detailed section: the
// speed-vs-error reference, else the first test's (a study without [[shear_test.setting]] has
// one, unnamed).
std::string PrimarySetting(const json& study) {
  if (study.contains("shear_speed_vs_error"))
    return study.at("shear_speed_vs_error").at("reference").get<std::string>();
  const json& tests = study.at("shear_tests");
  return tests.empty() ? std::string() : tests[0].value("setting", std::string());
}

json PrimaryTests(const json& study) {
  const std::string setting = PrimarySetting(study);
  json tests = json::array();
  for (const json& t : study.at("shear_tests"))
    if (t.value("setting", std::string()) == setting) tests.push_back(t);
  return tests;
}

// "53.8 +- 4.1 (+2.3)": the setting's mean and seed sd, and its difference from the reference;
// a cross where the difference exceeds the seed scatter.
std::string QuantityCell(const json& q) {
  if (!q.at("mean").is_number())
    return q.at("reference_mean").is_number() ? "none (the reference has one) x" : "none";
  std::string cell = Num(q.at("mean"));
  if (q.at("sd").is_number()) cell += " +- " + Num(q.at("sd"), 2);
  if (q.at("difference").is_number())
    cell += fmt::format(" ({:+.2g})", q.at("difference").get<double>());
  return cell + (q.at("within_seed_scatter").get<bool>() ? "" : " x");
}

// The largest |difference| / scatter of a row (0 where nothing is comparable).
double WorstRatio(const json& row) {
  double worst = 0;
  for (const json& q : row.at("quantities"))
    if (q.at("difference").is_number() && q.at("scatter").is_number() &&
        q.at("scatter").get<double>() > 0)
      worst = std::max(worst,
                       std::abs(q.at("difference").get<double>()) / q.at("scatter").get<double>());
  return worst;
}

void AddShearSpeedTable(HtmlReport& report, const json& sve, const std::string& source) {
  const json& rows = sve.at("rows");
  std::vector<std::string> cases;
  for (const json& r : rows)
    if (std::find(cases.begin(), cases.end(), r.at("case").get<std::string>()) == cases.end())
      cases.push_back(r.at("case").get<std::string>());
  const std::string reference = sve.at("reference").get<std::string>();
  for (const std::string& c : cases) {
    double reference_steps = 0;
    for (const json& r : rows)
      if (r.at("case") == c && r.at("setting") == reference)
        reference_steps = r.at("particle_steps").get<double>();
    Table t{fmt::format("Case {}: each setting's mean +- seed sd over its fill seeds and (in "
                        "brackets) its difference from the reference {}; x: outside the seed "
                        "scatter.",
                        c, reference),
            source,
            {"setting", "I", "width [d]", "seeds", "particle-steps per test", "cost / reference",
             "wall time per test [s]"},
            {}};
    bool header_done = false;
    for (const json& r : rows) {
      if (r.at("case") != c) continue;
      if (!header_done) {
        for (const json& q : r.at("quantities"))
          t.header.push_back(q.at("name").get<std::string>() + " [" +
                             q.at("unit").get<std::string>() + "]");
        t.header.push_back("within the seed scatter");
        header_done = true;
      }
      const double steps = r.at("particle_steps").get<double>();
      std::vector<std::string> cells{r.at("setting").get<std::string>(),
                                     Num(r.at("inertial_number")),
                                     Num(r.at("cell_width_diameters")),
                                     std::to_string(r.at("seeds").get<int>()),
                                     Num(steps),
                                     reference_steps > 0 ? Num(steps / reference_steps, 2) : "-",
                                     Num(r.at("wall_seconds"))};
      for (const json& q : r.at("quantities")) cells.push_back(QuantityCell(q));
      cells.push_back(r.at("comparable").get<bool>() ? "yes" : "no");
      t.rows.push_back(cells);
    }
    report.AddTable(t);
  }
  Plot p{"Shear tester: cost against the largest error in units of the seed scatter",
         "particle-steps per test",
         "largest |mean - reference mean| / seed scatter",
         {},
         std::nullopt};
  p.log_x = true;
  int hue = 0;
  double lo = 0, hi = 0;
  for (const std::string& c : cases) {
    Series s{c, {}, {}, SeriesStyle::kPoints, kHues[hue++ % 6], false};
    for (const json& r : rows)
      if (r.at("case") == c && r.at("particle_steps").get<double>() > 0) {
        s.x.push_back(r.at("particle_steps").get<double>());
        s.y.push_back(WorstRatio(r));
        lo = lo == 0 ? s.x.back() : std::min(lo, s.x.back());
        hi = std::max(hi, s.x.back());
      }
    if (!s.x.empty()) p.series.push_back(s);
  }
  if (p.series.empty()) return;
  p.series.push_back(
      Series{"seed scatter", {lo, hi}, {1, 1}, SeriesStyle::kLines, "#7f7f7f", true});
  report.AddFigure(RenderSvg(p, "jsve"),
                   "Each (case, setting): its cost and its largest difference from the reference "
                   "in units of the pooled single-seed standard deviation; at or below the dashed "
                   "line the setting moves no quantity more than a change of fill seed does.",
                   source);
}

}  // namespace

std::string JenikeBminCell(const json& study, const std::string& case_name) {
  if (!study.contains("shear_tests")) return "no [shear_test] in this study";
  std::string cell;
  for (const json& t : PrimaryTests(study))
    if (t.at("name") == case_name) cell += (cell.empty() ? "" : "; ") + BminOf(t);
  return cell.empty() ? "not shear-tested" : cell;
}

void AddShearSpeedVsErrorSection(HtmlReport& report, const json& study, const std::string& dir) {
  std::string file = dir + "/study.json", source = "study.json (shear_speed_vs_error)";
  json companion;
  if (!study.contains("shear_speed_vs_error")) {
    file = dir + "/shear_speed_vs_error/study.json";
    if (!fs::exists(file)) return;
    companion = ReadJsonFile(file);  // a damaged file is named, in words
    if (!companion.contains("shear_speed_vs_error")) return;
    source = "shear_speed_vs_error/study.json (shear_speed_vs_error)";
  }
  const json& sve = study.contains("shear_speed_vs_error") ? study.at("shear_speed_vs_error")
                                                           : companion.at("shear_speed_vs_error");
  // A fault in the table's own keys names its file and key, not a raw library message.
  ReadingJson(file, "shear_speed_vs_error", [&] {
    report.AddSection("Shear tester: speed against error");
    report.AddParagraph(
        "The virtual shear test of the same materials at several settings (inertial number of "
        "the shear phases, cell width), each with several cell fill seeds, against the reference "
        "setting " +
        sve.at("reference").get<std::string>() +
        " (studies/shear_speed_vs_error.toml). Rule: " + sve.at("rule").get<std::string>() +
        ". With few seeds the test has little power against a bias smaller than the scatter; the "
        "differences are shown so that it can be judged. Recommendation: " +
        sve.at("recommendation").get<std::string>() + ".");
    AddShearSpeedTable(report, sve, source);
  });
}

void AddShearTestSection(HtmlReport& report, const json& study) {
  if (!study.contains("shear_tests") || study.at("shear_tests").empty()) return;
  const json tests = PrimaryTests(study);
  if (tests.empty()) return;
  const bool seeds = SeveralSeeds(tests);
  report.AddSection("Virtual shear test and Jenike's b_min");
  report.AddParagraph(
      "Each case's material (particles, contact model, cohesion k, time step of its scene) sheared "
      "in a periodic "
      "cell between glued grain layers under a servo-controlled normal stress (silo dem "
      "shear-test, "
      "docs/shear_test.md): pre-shear to steady state and shear to failure per consolidation "
      "level, and a wall "
      "test on the hopper's wall material. The Jenike chain (silo jenike) turns the points into "
      "yield loci, the "
      "flow function, the flow factor ff of the radial stress field for the case's cone, and b_min "
      "= H "
      "sigma_c,crit / (rho_b g).");
  Table t{
      "Jenike's chain on the DEM shear tests. sigma_1,crit is where the flow function meets "
      "sigma_1/ff; "
      "'extrapolated' means it lies outside the tested consolidation stresses.",
      "study.json (shear_tests); each test's shear_test.toml and summary.json",
      {"case", "seed", "k [J/m^3]", "flow function", "phi_e [deg]", "phi_x [deg]", "ff",
       "sigma_1,crit [Pa]", "sigma_c,crit [Pa]", "rho_b [kg/m^3]", "b_min [mm]", "b_min/b",
       "largest I", "particle-steps", "wall time [s]"},
      {}};
  for (const json& s : tests) {
    const bool ok = !s.contains("jenike_error");
    auto field = [&](const char* key, double scale = 1, int digits = 3) {
      return ok && s.at(key).is_number() ? Num(s.at(key).get<double>() * scale, digits)
                                         : std::string("-");
    };
    t.rows.push_back(
        {s.at("name").get<std::string>(), std::to_string(s.at("seed").get<std::uint64_t>()),
         Num(s.at("cohesion_energy_density")),
         ok ? s.at("flow_function").get<std::string>() : s.at("jenike_error").get<std::string>(),
         field("phi_e_deg"), field("phi_x_deg"), field("flow_factor"), field("sigma_1_crit"),
         field("sigma_c_crit"),
         ok && s.at("bulk_density_crit").get<double>() > 0 ? Num(s.at("bulk_density_crit")) : "-",
         field("b_min", 1e3), BminOf(s), Num(s.at("max_inertial_number")),
         Num(s.at("particle_steps")), Num(s.at("wall_seconds"), 3)});
  }
  report.AddTable(t);
  Table levels{
      "Per consolidation level: the steady pre-shear point, the linear yield locus through the "
      "failure "
      "points, and its Mohr circles.",
      "study.json (shear_tests: levels)",
      {"case", "seed", "level", "sigma_pre [Pa]", "tau_pre/sigma_pre", "phi_lin [deg]",
       "tau_c [Pa]", "sigma_1 [Pa]", "sigma_c [Pa]", "phi_e [deg]", "rho_b [kg/m^3]"},
      {}};
  for (const json& s : tests) {
    int i = 0;
    for (const json& l : s.at("levels"))
      levels.rows.push_back({s.at("name").get<std::string>(),
                             std::to_string(s.at("seed").get<std::uint64_t>()), std::to_string(++i),
                             Num(l.at("sigma_pre")),
                             Num(l.at("tau_pre").get<double>() / l.at("sigma_pre").get<double>()),
                             Num(l.value("phi_lin_deg", json())), Num(l.value("tau_c", json())),
                             Num(l.value("sigma_1", json())), Num(l.value("sigma_c", json())),
                             Num(l.value("phi_e_deg", json())), Num(l.at("bulk_density"), 4)});
  }
  if (!levels.rows.empty()) report.AddTable(levels);
  std::string warnings;
  for (const json& s : tests)
    for (const json& w : s.at("warnings"))
      warnings += Label(s, seeds) + ": " + w.get<std::string>() + ". ";
  if (!warnings.empty()) report.AddNote("Warnings of the shear tester: " + warnings);
  std::string refused;
  for (const json& s : tests)
    for (const json& w : s.value("levels_refused", json::array()))
      refused += Label(s, seeds) + ": " + w.get<std::string>() + ". ";
  if (!refused.empty())
    report.AddNote(
        "Levels the Jenike chain refused (the numbers above come from the other "
        "levels of the same test): " +
        refused);

  // The flow functions of all cases against each case's sigma_1/ff line.
  Plot ff{"Flow function sigma_c(sigma_1) and the flow-factor line sigma_1/ff",
          "sigma_1 [Pa]",
          "sigma_c [Pa]",
          {},
          std::nullopt};
  int hue = 0;
  for (const json& s : tests) {
    const std::string h = kHues[hue++ % 6];
    if (s.contains("jenike_error")) continue;
    Series points{Label(s, seeds) + " levels", {}, {}, SeriesStyle::kPoints, h, false};
    double top = 0;
    for (const json& l : s.at("levels")) {
      if (!l.contains("sigma_1")) continue;
      points.x.push_back(l.at("sigma_1").get<double>());
      points.y.push_back(l.at("sigma_c").get<double>());
      top = std::max(top, 1.2 * l.at("sigma_1").get<double>());
    }
    const double a = s.at("flow_function_linear").at("intercept").get<double>();
    const double b = s.at("flow_function_linear").at("slope").get<double>();
    Series fit{Label(s, seeds) + " linear fit",
               {0, top},
               {std::max(0.0, a), std::max(0.0, a + b * top)},
               SeriesStyle::kLines,
               h,
               false};
    ff.series.push_back(points);
    ff.series.push_back(fit);
    if (s.at("flow_factor").is_number()) {
      const double f = s.at("flow_factor").get<double>();
      ff.series.push_back(Series{
          Label(s, seeds) + " sigma_1/ff", {0, top}, {0, top / f}, SeriesStyle::kLines, h, true});
    }
  }
  if (!ff.series.empty())
    report.AddFigure(
        RenderSvg(ff, "jff"),
        "Measured (sigma_1, sigma_c) per level (points), the linear flow-function fit (line) and "
        "sigma_1/ff of the case's cone (dashed): b_min follows from where they cross.",
        "study.json (shear_tests: levels, flow_function_linear, flow_factor)");
  hue = 0;
  for (const json& s : tests) {
    const std::string label = Label(s, seeds);
    std::vector<std::pair<std::string, std::string>> groups;
    for (std::size_t i = 0; i < s.at("levels").size(); ++i)
      groups.emplace_back(fmt::format("level{}_", i + 1),
                          fmt::format("level {} (sigma_pre {:.0f} Pa)", i + 1,
                                      s.at("levels")[i].at("sigma_pre").get<double>()));
    groups.emplace_back("wall", "wall test");
    int part = 0;
    for (const auto& [prefix, what] : groups) {
      const Plot curves = CurvesPlot(s, label, prefix, what);
      if (curves.series.empty()) continue;
      report.AddFigure(
          RenderSvg(curves, fmt::format("jc{}_{}", hue, part++)),
          "Shear stress against the shear displacement of the lid: the pre-shear to steady state "
          "and "
          "each shear to failure from the pre-sheared state (or each wall-test stress).",
          s.at("dir").get<std::string>() + "/curves/" + prefix + "*.csv");
    }
    if (!s.at("levels").empty())
      report.AddFigure(
          RenderSvg(YieldLociPlot(s, label), fmt::format("jy{}", hue)),
          "Pre-shear and failure points of each level (markers), in the level's colour its linear "
          "yield locus (line), the steady-state Mohr circle through sigma_1 and the unconfined one "
          "through sigma_c (dashed).",
          "study.json (shear_tests: levels)");
    ++hue;
  }
}

}  // namespace silo::reports
