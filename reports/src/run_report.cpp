#include "silo/reports/run_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <sstream>

#include "report_json.hpp"
#include "silo/calibration/outflow_curve.hpp"
#include "silo/calibration/tomas_fit.hpp"
#include "silo/core/atomic_file.hpp"
#include "silo/core/csv.hpp"
#include "silo/core/error.hpp"
#include "silo/hopper/run_fit.hpp"
#include "silo/hopper/run_record.hpp"
#include "silo/hopper/scene_io.hpp"
#include "silo/hopper/scene_variants.hpp"
#include "silo/reports/html_report.hpp"
#include "silo/reports/svg_plot.hpp"
#include "silo/tomas/outflow_prediction.hpp"

namespace silo::reports {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Colours shared by the figures: DEM data dark grey, fitted TOMAS red, predicted TOMAS blue.
constexpr const char* kDemColor = "#3a3a3a";
constexpr const char* kFitColor = "#c0392b";
constexpr const char* kPredictedColor = "#1f5fbf";

/// A finite number under `key`, or nothing (missing, null, not a number).
std::optional<double> Number(const json& j, const std::string& key) {
  if (!j.is_object() || !j.contains(key) || !j.at(key).is_number()) return std::nullopt;
  const double v = j.at(key).get<double>();
  if (!std::isfinite(v)) return std::nullopt;
  return v;
}

std::string Text(const json& j, const std::string& key, const std::string& missing) {
  if (!j.contains(key) || j.at(key).is_null()) return missing;
  const json& v = j.at(key);
  if (v.is_string()) return v.get<std::string>().empty() ? missing : v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  if (v.is_number_integer()) return fmt::format("{}", v.get<long long>());
  if (v.is_number()) return fmt::format("{:.6g}", v.get<double>());
  return v.dump();
}

/// 4 significant digits; refuses non-finite values (a report never prints NaN).
std::string Num(double v, int digits = 4) {
  if (!std::isfinite(v)) throw Error("internal: a non-finite value reached the report");
  return fmt::format("{:.{}g}", v, digits);
}

/// A standard error, or words if Ceres' covariance gave none.
std::string StdErr(double v, double scale) {
  return std::isfinite(v) ? Num(v * scale, 2) : "not available";
}

std::string OrMissing(const std::optional<double>& v, double scale, const std::string& missing,
                      int digits = 4) {
  return v ? Num(*v * scale, digits) : missing;
}

/// Runs `section`; a data problem (missing or bad file, failed fit) becomes a note in words.
/// gnuplot failures are not data problems: they propagate.
void Guarded(HtmlReport& report, const std::string& what, const std::function<void()>& section) {
  try {
    section();
  } catch (const PlotError&) {
    throw;
  } catch (const Error& e) {
    report.AddNote(what + " could not be shown: " + e.what());
  } catch (const json::exception& e) {
    report.AddNote(what + " could not be shown: summary.json " + JsonFaultInWords(e));
  }
}

struct RunFiles {
  std::string dir;
  const hopper::HopperScene* scene =
      nullptr;              ///< the run's scene when the caller knows it (a study case)
  std::string scene_label;  ///< where that scene came from
  std::string File(const std::string& name) const { return (fs::path(dir) / name).string(); }
  bool Has(const std::string& name) const { return fs::is_regular_file(File(name)); }
};

/// The TOMAS parameters of the run (scene file + the run's outlet porosity), or why there are none.
struct TomasBase {
  std::optional<hopper::HopperScene> scene;  ///< the run's scene, once found and unchanged
  std::optional<tomas::OutflowParameters> params;
  std::string scene_path;
  std::string reason;  ///< why params is empty
};

std::string FitWindowRule(const hopper::RunFitWindow& w) {
  return w.stationary ? "the end of the stationary window"
                      : "80 % of the mass discharged: no stationary window";
}

// The scene file named in summary.json: as written by `silo dem run` (relative to where it ran),
// else relative to the run folder or one of its parents (out/<study>/<run> under the repository).
// Empty, with the reason in *reason, when it is not found.
std::string FindSceneFile(const RunFiles& run, const json& summary, std::string* reason) {
  const std::string scene_file = Text(summary, "scene_file", "");
  if (scene_file.empty()) {
    *reason = "summary.json names no scene file";
    return "";
  }
  std::vector<fs::path> candidates{fs::path(scene_file)};
  if (fs::path(scene_file).is_relative()) {
    fs::path base = fs::absolute(run.dir);
    for (int up = 0; up < 4 && !base.empty(); ++up, base = base.parent_path())
      candidates.push_back(base / scene_file);
  }
  for (const fs::path& c : candidates)
    if (fs::is_regular_file(c)) return c.string();
  *reason = "the scene file " + scene_file +
            " named in summary.json was not found (looked where the run was started and above the "
            "run folder)";
  return "";
}

TomasBase ResolveTomasBase(const RunFiles& run, const json& summary) {
  TomasBase out;
  // A study case's scene is the base scene with the case's overrides (given); a single run's is the
  // scene file it names.
  if (run.scene != nullptr) {
    out.scene_path = run.scene_label;
  } else {
    out.scene_path = FindSceneFile(run, summary, &out.reason);
    if (out.scene_path.empty()) return out;
  }
  const hopper::HopperScene scene =
      run.scene != nullptr ? *run.scene : hopper::ReadScene(out.scene_path);
  const std::string echo = Text(summary, "scene_echo", "");
  if (!echo.empty() && hopper::DescribeScene(scene) != echo) {
    out.reason = run.scene != nullptr
                     ? "the scene of " + run.scene_label +
                           " differs from the scene_echo in summary.json (the study "
                           "or its scene was edited after the run)"
                     : "the scene file " + out.scene_path +
                           " differs from the scene_echo in summary.json (it was edited after the "
                           "run), so its "
                           "parameters would not describe this run";
    return out;
  }
  out.scene = scene;
  const std::optional<double> porosity = Number(summary, "outlet_porosity");
  if (!porosity || *porosity <= 0 || *porosity >= 1) {
    out.reason =
        "summary.json has no outlet porosity in (0, 1) (no stationary outflow was measured)";
    return out;
  }
  tomas::OutflowParameters p = hopper::TomasParametersOf(scene, *porosity);
  p.b_min = 0.0;
  RequireValid(p);
  out.params = p;
  return out;
}

void SummarySection(HtmlReport& report, const json& s) {
  report.AddSection("Summary");
  const bool arched = s.value("arched", false);
  const std::string no_window = "not measured (no stationary window)";
  const auto window = s.contains("stationary_window") ? s.at("stationary_window") : json::object();
  const std::optional<double> t_start = Number(window, "t_start"), t_end = Number(window, "t_end");
  const json derived = s.contains("derived") ? s.at("derived") : json::object();
  const std::optional<double> t76 = Number(s, "t76_measured");
  std::string arched_text = "no";
  if (arched) {
    const std::optional<double> at = Number(s, "arched_at");
    arched_text = at ? "yes, no flow from t = " + Num(*at) + " s" : "yes";
  }
  Table t{"Measured discharge of the run (steady values over the stationary window).",
          "summary.json",
          {"quantity", "value", "unit"},
          {}};
  t.rows = {
      {"scene", Text(s, "scene", "not named"), "-"},
      {"end of the run", Text(s, "end_reason", "not recorded"), "-"},
      {"steady mass flow", OrMissing(Number(s, "mass_flow_steady"), 1e3, no_window), "g/s"},
      {"steady outlet velocity", OrMissing(Number(s, "v_outlet_steady"), 1.0, no_window), "m/s"},
      {"outlet porosity", OrMissing(Number(s, "outlet_porosity"), 1.0, no_window), "-"},
      {"t76 measured (76 % of the steady outlet velocity)",
       t76 && *t76 > 0 ? Num(*t76 * 1e3) : std::string("not measured"), "ms"},
      {"stationary window",
       t_start && t_end ? Num(*t_start) + " to " + Num(*t_end) : std::string("none found"), "s"},
      {"arched", arched_text, "-"},
      {"particles", Text(s, "particles", "not recorded"), "-"},
      {"time steps (all phases)", Text(s, "steps", "not recorded"), "-"},
      {"wall time", OrMissing(Number(s, "wall_time_s"), 1.0, "not recorded"), "s"},
      {"particle-steps per second",
       OrMissing(Number(s, "particle_steps_per_second"), 1.0, "not recorded", 3), "1/s"},
      {"time step", OrMissing(Number(derived, "time_step"), 1e6, "not recorded"), "µs"},
      {"Rayleigh time", OrMissing(Number(derived, "rayleigh_time"), 1e6, "not recorded"), "µs"},
      {"time step / bound", OrMissing(Number(derived, "time_step_fraction"), 1.0, "not recorded"),
       "-"},
      {"discharged mass / initial mass",
       OrMissing(Number(s, "discharged_mass"), 1e3, "not recorded") + " / " +
           OrMissing(Number(s, "initial_mass"), 1e3, "not recorded"),
       "g"},
  };
  report.AddTable(t);
}

void VelocitySection(HtmlReport& report, const RunFiles& run, const json& s, int& plot_id) {
  report.AddSection("Outlet velocity over time (paper Fig. 4)");
  if (!run.Has("timeseries.csv")) {
    report.AddNote(
        "timeseries.csv is missing from the run folder, so there is no outlet velocity to show.");
    return;
  }
  const CsvTable ts = CsvTable::Read(run.File("timeseries.csv"));
  const std::vector<double> t = ts.ColumnValues("t", "timeseries.csv"),
                            v = ts.ColumnValues("v_outlet", "timeseries.csv");
  if (t.empty()) {
    report.AddNote("timeseries.csv has no rows.");
    return;
  }
  Plot plot{"Outlet velocity", "t [s]", "v outlet [m/s]", {}, std::nullopt};
  plot.series.push_back({"DEM (timeseries.csv)", t, v, SeriesStyle::kPoints, kDemColor, false});

  std::string sources = "timeseries.csv (t, v_outlet)";
  TomasBase base;
  Guarded(report, "The TOMAS parameters of the scene", [&] { base = ResolveTomasBase(run, s); });
  if (!base.params && !base.reason.empty()) report.AddNote("No TOMAS curves: " + base.reason + ".");
  if (base.params)
    sources +=
        "; TOMAS parameters from " + base.scene_path + " with the outlet porosity of summary.json";

  // Predicted without fitting: geometry, particles, air and outlet porosity; b_min = 0.
  std::optional<tomas::OutflowPrediction> predicted;
  if (base.params) {
    Guarded(report, "The TOMAS prediction", [&] {
      predicted = tomas::Predict(*base.params);
      if (!predicted->discharges) {
        report.AddNote("TOMAS predicts no discharge for these parameters: " + predicted->verdict +
                       ".");
        return;
      }
      std::vector<double> grid;
      const double t_last = t.back();
      for (int i = 0; i <= 200; ++i) grid.push_back(t_last * i / 200.0);
      const tomas::OutflowCurve curve = tomas::ComputeOutflowCurve(*base.params, grid);
      plot.series.push_back({"TOMAS predicted (no fit, b_min = 0)", curve.t, curve.v,
                             SeriesStyle::kLines, kPredictedColor, true});
    });
  }

  // Fitted: t76 and b_min by the one rule of hopper/run_fit.hpp (the study's fit of this run).
  std::optional<calibration::TomasFitResult> fit;
  hopper::RunFitWindow window;
  if (base.scene) {
    Guarded(report, "The TOMAS fit", [&] {
      std::string note;
      fit = hopper::FitTomasToRun(*base.scene, run.dir, &note, &window);
      if (!fit) {
        report.AddNote("No TOMAS fit: " + note + ".");
        return;
      }
      plot.series.push_back({fmt::format("TOMAS fitted (t ≤ {:.3g} s)", window.t_max), fit->t,
                             fit->v_fit, SeriesStyle::kLines, kFitColor, false});
    });
  }
  report.AddFigure(
      RenderSvg(plot, fmt::format("p{}", ++plot_id)),
      "Mean axial velocity of the particles in the outlet zone over time from the opening of "
      "the outlet: DEM points, the TOMAS curve (Eq. 1) fitted to them and the TOMAS curve "
      "predicted from geometry, particles, air and outlet porosity alone.",
      sources);
  if (!fit) return;

  std::vector<double> residual(fit->t.size());
  for (std::size_t i = 0; i < residual.size(); ++i) residual[i] = fit->v[i] - fit->v_fit[i];
  Plot res{"Residuals of the TOMAS fit", "t [s]", "v DEM - v TOMAS fitted [m/s]", {}, std::nullopt};
  res.series.push_back({"residual", fit->t, residual, SeriesStyle::kPoints, kFitColor, false});
  res.zero_line = true;
  res.height = 300;
  report.AddFigure(
      RenderSvg(res, fmt::format("p{}", ++plot_id)),
      "Residuals of the fit: DEM outlet velocity minus the fitted TOMAS curve, over "
      "the fit window.",
      fmt::format("timeseries.csv (t ≤ {:.3g} s: {})", window.t_max, FitWindowRule(window)));

  const double b = hopper::TomasParametersOf(*base.scene, window.porosity).outlet_width;
  Table ft{
      fmt::format("TOMAS fit of t76 and b_min to the outlet velocity ({} points, {}, Ceres {}).",
                  fit->points,
                  fit->noise_estimated ? "noise estimated from the curve" : "noise from the data",
                  fit->converged ? "converged" : "did not converge"),
      fmt::format(
          "timeseries.csv up to {:.3g} s ({}); fixed parameters from {} with porosity {:.3g}{} "
          "(hopper/run_fit.hpp)",
          window.t_max, FitWindowRule(window), base.scene_path, window.porosity,
          window.porosity_measured ? " (measured, clamped to [0.3, 0.95])"
                                   : " (default: none measured)"),
      {"parameter", "value", "standard error", "unit"},
      {}};
  ft.rows = {{"t76", Num(fit->t76 * 1e3), StdErr(fit->t76_stderr, 1e3), "ms"},
             {"b_min", Num(fit->b_min * 1e3), StdErr(fit->b_min_stderr, 1e3), "mm"},
             {"b_min / b", Num(fit->b_min / b), StdErr(fit->b_min_stderr, 1.0 / b), "-"},
             {"v_st of the fitted curve", Num(fit->v_st), "(derived)", "m/s"},
             {"rms residual", Num(fit->rms, 3), "(of the fit)", "m/s"},
             {"R²", Num(fit->r2, 5), "(of the fit)", "-"}};
  report.AddTable(ft);

  Table cmp{
      "Steady outlet velocity and t76: DEM, TOMAS fitted and TOMAS predicted without fitting.",
      "summary.json (DEM); the fit above; tomas::Predict with the scene's parameters and b_min = 0",
      {"quantity", "DEM", "TOMAS fitted", "TOMAS predicted", "unit"},
      {}};
  const std::optional<double> v_dem = Number(s, "v_outlet_steady"),
                              t76_dem = Number(s, "t76_measured");
  const bool have_prediction = predicted && predicted->discharges && predicted->t76;
  cmp.rows = {{"steady outlet velocity", OrMissing(v_dem, 1.0, "not measured"), Num(fit->v_st),
               have_prediction ? Num(predicted->v_st) : std::string("no discharge"), "m/s"},
              {"t76", t76_dem && *t76_dem > 0 ? Num(*t76_dem * 1e3) : std::string("not measured"),
               Num(fit->t76 * 1e3),
               have_prediction ? Num(*predicted->t76 * 1e3) : std::string("no discharge"), "ms"}};
  report.AddTable(cmp);
}

void MassFlowSection(HtmlReport& report, const RunFiles& run, const json& s, int& plot_id) {
  report.AddSection("Mass flow over time (paper Fig. 8)");
  if (!run.Has("timeseries.csv")) {
    report.AddNote(
        "timeseries.csv is missing from the run folder, so there is no mass flow to show.");
    return;
  }
  const CsvTable ts = CsvTable::Read(run.File("timeseries.csv"));
  std::vector<double> t = ts.ColumnValues("t", "timeseries.csv"),
                      m = ts.ColumnValues("mass_flow", "timeseries.csv");
  if (t.empty()) {
    report.AddNote("timeseries.csv has no rows.");
    return;
  }
  for (double& x : m) x *= 1e3;
  Plot plot{"Mass flow through the outlet", "t [s]", "mass flow [g/s]", {}, std::nullopt};
  plot.series.push_back({"DEM (timeseries.csv)", t, m, SeriesStyle::kLines, kDemColor, false});
  std::string source = "timeseries.csv (t, mass_flow)";
  const json window = s.contains("stationary_window") ? s.at("stationary_window") : json::object();
  const std::optional<double> t0 = Number(window, "t_start"), t1 = Number(window, "t_end");
  const std::optional<double> steady = Number(s, "mass_flow_steady");
  if (t0 && t1 && steady && *steady > 0) {
    plot.series.push_back({"steady mean over the stationary window (summary.json)",
                           {*t0, *t1},
                           {*steady * 1e3, *steady * 1e3},
                           SeriesStyle::kLines,
                           kFitColor,
                           false});
    source += "; steady value and window from summary.json";
  }
  report.AddFigure(
      RenderSvg(plot, fmt::format("p{}", ++plot_id)),
      "Mass of the particles crossing the outlet plane per output interval (each particle counted "
      "once), over time from the opening.",
      source);
}

// The outlet-velocity profile: radial (annuli of r) for a cone, across the slot (strips of x over
// the full width) for a plane-flow slot hopper.
void ProfileSection(HtmlReport& report, const RunFiles& run, bool slot, int& plot_id) {
  const std::string file = slot ? "slot_profile.csv" : "radial_profile.csv";
  const std::string column = slot ? "x" : "r";
  report.AddSection(
      slot ? "Profile of the outlet velocity across the slot (plane-flow counterpart of Fig. 7)"
           : "Radial profile of the outlet velocity (paper Fig. 7)");
  if (!run.Has(file)) {
    report.AddNote(file +
                   " is missing from the run folder (it is averaged over the stationary "
                   "window, so a run without one has no profile).");
    return;
  }
  const CsvTable rp = CsvTable::Read(run.File(file));
  const auto r = rp.ColumnValues(column, file), v = rp.ColumnValues("v_axial", file),
             n = rp.ColumnValues("samples", file);
  Series ser{"DEM, averaged over the stationary window",
             {},
             {},
             SeriesStyle::kLinesPoints,
             kDemColor,
             false};
  for (std::size_t i = 0; i < r.size(); ++i)
    if (n[i] > 0) {
      ser.x.push_back(r[i] * 1e3);
      ser.y.push_back(v[i]);
    }
  if (ser.x.empty()) {
    report.AddNote(file + (slot ? " has no strip" : " has no annulus") +
                   " with samples (no stationary outflow was measured).");
    return;
  }
  Plot plot{
      slot ? "Axial outlet velocity across the slot" : "Axial outlet velocity across the outlet",
      column + " [mm]",
      "v axial [m/s]",
      {ser},
      std::nullopt};
  report.AddFigure(
      RenderSvg(plot, fmt::format("p{}", ++plot_id)),
      slot ? "Mean axial velocity of the particles in the outlet zone in strips of x across "
             "the slot, over its periodic depth (strips without samples are left out)."
           : "Mean axial velocity of the particles in the outlet zone in annuli of radius r "
             "(annuli without samples are left out).",
      file + " (" + column + ", v_axial, samples)");
}

void FieldSection(HtmlReport& report, const RunFiles& run, bool slot, int& plot_id) {
  report.AddSection("Porosity and velocity in the hopper (paper Figs. 3, 5, 6)");
  const std::string across = slot ? "x" : "r";
  const std::regex name_pattern(R"(fields_t([0-9.eE+-]+)\.csv)");
  std::vector<std::pair<double, std::string>> files;
  for (const auto& entry : fs::directory_iterator(run.dir)) {
    std::smatch m;
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && std::regex_match(name, m, name_pattern)) {
      try {
        files.emplace_back(std::stod(m[1].str()), name);
      } catch (const std::exception&) {
        report.AddNote(name + " is not named fields_t<time>.csv with a number; it is left out.");
      }
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    report.AddNote(
        "The run folder has no fields_t*.csv (the scene's output.field_times is empty, or the run "
        "ended before the first field time).");
    return;
  }
  for (const auto& file : files) {
    const double time = file.first;
    const std::string& name = file.second;
    Guarded(report, name, [&] {
      const CsvTable f = CsvTable::Read(run.File(name));
      std::vector<double> r = f.ColumnValues(across, name), z = f.ColumnValues("z", name);
      for (double& x : r) x *= 1e3;
      for (double& x : z) x *= 1e3;
      if (r.empty()) throw Error(name + " has no rows");
      struct Quantity {
        const char* column;
        const char* label;
        const char* what;
        std::optional<double> lo, hi;
      };
      for (const Quantity& q :
           {Quantity{"porosity", "porosity [-]", "Porosity", std::nullopt, 1.0},
            Quantity{"speed", "speed [m/s]", "Particle speed", std::nullopt, std::nullopt}}) {
        FieldMap map{r, z, f.ColumnValues(q.column, name), q.label, !slot, q.lo, q.hi};
        Plot plot{
            fmt::format("{} at t = {:.4g} s", q.what, time), across + " [mm]", "z [mm]", {}, map};
        plot.equal_axes = true;
        plot.height = 520;
        report.AddFigure(
            RenderSvg(plot, fmt::format("p{}", ++plot_id)),
            fmt::format(
                "{} in {} at t = {:.4g} s after opening ({}; outlet at z = 0; empty space "
                "has porosity 1 and speed 0).",
                q.what,
                slot ? "the x-z plane of the slot hopper" : "an axial section of the hopper", time,
                slot ? "plane coarse-grained field, averaged over the periodic depth"
                     : "axisymmetric coarse-grained field, mirrored about the axis"),
            name + " (" + across + ", z, " + q.column + ")");
      }
    });
  }
}

void SceneTable(HtmlReport& report, const json& s) {
  const std::string echo = Text(s, "scene_echo", "");
  if (echo.empty()) {
    report.AddNote(
        "summary.json has no scene_echo, so the scene parameters of the run cannot be listed.");
    return;
  }
  Table t{"Scene parameters as the run used them (SI units; numbers as stored).",
          "summary.json (scene_echo)",
          {"parameter", "value"},
          {}};
  std::istringstream lines(echo);
  std::string line, section;
  while (std::getline(lines, line)) {
    if (line.empty()) continue;
    if (line.front() == '[') {
      section = line;
      section.erase(std::remove(section.begin(), section.end(), '['), section.end());
      section.erase(std::remove(section.begin(), section.end(), ']'), section.end());
      continue;
    }
    const std::size_t eq = line.find(" = ");
    if (eq == std::string::npos) continue;
    std::string key = line.substr(0, eq), value = line.substr(eq + 3);
    if (value.empty() || value == "\"\"") value = "(empty)";
    t.rows.push_back({section.empty() ? key : section + "." + key, value});
  }
  if (!t.rows.empty()) report.AddTable(t);
}

void MetadataSection(HtmlReport& report, const RunFiles& run, const json& s) {
  const json derived = s.contains("derived") ? s.at("derived") : json::object();
  std::string warnings = "none";
  if (derived.contains("time_step_warnings") && derived.at("time_step_warnings").is_array() &&
      !derived.at("time_step_warnings").empty()) {
    warnings.clear();
    for (const auto& w : derived.at("time_step_warnings"))
      warnings += (warnings.empty() ? "" : "; ") + w.dump();
  }
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
  report.AddMetadata({{"run folder", fs::absolute(run.dir).lexically_normal().string()},
                      {"scene file", Text(s, "scene_file", "not named")},
                      {"run completed", Text(s, "completed", "not recorded")},
                      {"threads", Text(s, "threads", "not recorded")},
                      {"settled", Text(s, "settled", "not recorded")},
                      {"settle time [s]", Text(s, "settle_time", "not recorded")},
                      {"settle steps", Text(s, "settle_steps", "not recorded")},
                      {"packing reused from the cache", Text(s, "packing_reused", "not recorded")},
                      {"Hertz time [s]", Text(derived, "hertz_time", "not recorded")},
                      {"time-step warnings", warnings},
                      {"report written by", "silo " SILO_VERSION " (silo report)"},
                      {"report written at", stamp}},
                     "summary.json; the last two rows from the report generator");
  SceneTable(report, s);
}

}  // namespace

void WriteRunReport(const std::string& run_dir, const std::string& html_path) {
  WriteRunReport(run_dir, html_path, nullptr, "");
}

void WriteRunReport(const std::string& run_dir, const std::string& html_path,
                    const hopper::HopperScene* scene, const std::string& scene_label) {
  const RunFiles run{run_dir, scene, scene_label};
  if (!fs::is_directory(run_dir)) throw Error("silo report: " + run_dir + " is not a folder");
  if (!run.Has("summary.json"))
    throw Error("silo report: " + run_dir +
                " has no summary.json; is it the --out folder of silo dem run?");
  json summary;
  try {
    summary = json::parse(ReadFile(run.File("summary.json")));
  } catch (const json::exception& e) {
    throw InputError({run.File("summary.json"), 0}, "(whole file)", "", JsonFaultInWords(e));
  }
  if (!summary.is_object())
    throw Error("silo report: " + run.File("summary.json") + " is not a JSON object");

  HtmlReport report("Hopper discharge: " + Text(summary, "scene", "unnamed scene"));
  // The run record's rules (hopper/run_record.hpp): a summary.json that breaks them is said so in
  // words, and what it does hold is still shown.
  try {
    hopper::ReadRunRecord(run.File("summary.json"));
  } catch (const InputError& e) {
    report.AddNote(std::string("summary.json is not a complete run record (") + e.what() +
                   "); the report shows what it holds.");
  }
  report.AddParagraph(
      "Report of the DEM run in " + fs::absolute(run_dir).lexically_normal().string() +
      ". Every number comes from the files of that folder; each table and figure names its "
      "source. Times are from the opening of the outlet.");
  int plot_id = 0;
  Guarded(report, "The summary", [&] { SummarySection(report, summary); });
  Guarded(report, "The outlet velocity", [&] { VelocitySection(report, run, summary, plot_id); });
  Guarded(report, "The mass flow", [&] { MassFlowSection(report, run, summary, plot_id); });
  const bool slot = Text(summary, "geometry", "cone") == "slot";
  Guarded(report, "The outlet profile", [&] { ProfileSection(report, run, slot, plot_id); });
  Guarded(report, "The fields", [&] { FieldSection(report, run, slot, plot_id); });
  Guarded(report, "The metadata", [&] { MetadataSection(report, run, summary); });
  report.Write(html_path);
}

}  // namespace silo::reports
