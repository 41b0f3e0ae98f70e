#include "silo/reports/study_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "arching_report.hpp"
#include "report_json.hpp"
#include "shear_test_report.hpp"
#include "silo/core/atomic_file.hpp"
#include "silo/core/constants.hpp"
#include "silo/core/csv.hpp"
#include "silo/core/error.hpp"
#include "silo/dem/material.hpp"
#include "silo/hopper/scene_io.hpp"
#include "silo/hopper/scene_variants.hpp"
#include "silo/reports/html_report.hpp"
#include "silo/reports/run_report.hpp"
#include "silo/reports/svg_plot.hpp"
#include "silo/studies/study.hpp"
#include "silo/tomas/closed_form_outflow.hpp"
#include "silo/tomas/rate_equation.hpp"

namespace silo::reports {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// What the sections below read from study.json, each key with its type: a damaged file is refused
// here with the key, before a section indexes a short array (a "bracket" of [] crashed the report).
// Keys read only in some cases (a steady value of a flowing run) are typed where present.
const std::vector<JsonRule> kStudyShape = {
    {"study", JsonKind::kString},
    {"scene", JsonKind::kString},
    {"study_file", JsonKind::kString, false},
    {"dem_runs", JsonKind::kInteger},
    {"cached_runs", JsonKind::kInteger},
    {"wall_time_s", JsonKind::kNumber},
    {"cases", JsonKind::kArray},
    {"cases/*", JsonKind::kObject},
    {"cases/*/name", JsonKind::kString},
    {"cases/*/run_dir", JsonKind::kString},
    {"cases/*/arched", JsonKind::kBool},
    {"cases/*/cohesion_energy_density", JsonKind::kNumber},
    {"cases/*/wall_time_s", JsonKind::kNumber},
    {"cases/*/particle_steps_per_second", JsonKind::kNumber},
    {"cases/*/v_outlet_steady", JsonKind::kNumber},
    {"cases/*/mass_flow_steady", JsonKind::kNumber, false},
    {"cases/*/outlet_porosity", JsonKind::kNumber, false},
    {"cases/*/t76_measured", JsonKind::kNumber, false},
    {"cases/*/mass_flow_bulk", JsonKind::kNumber, false},
    {"cases/*/v_outlet_bulk", JsonKind::kNumber, false},
    {"cases/*/paper_b_min_over_b", JsonKind::kNumber, false},
    {"cases/*/paper_cohesion_energy_density", JsonKind::kNumber, false},
    {"cases/*/tomas_fit", JsonKind::kObject},
    {"cases/*/tomas_fit/t76", JsonKind::kNumber, false},
    {"cases/*/tomas_fit/t76_stderr", JsonKind::kNumber, false},
    {"cases/*/tomas_fit/b_min", JsonKind::kNumber, false},
    {"cases/*/tomas_fit/b_min_over_b", JsonKind::kNumber, false},
    {"cases/*/tomas_fit/v_st", JsonKind::kNumber, false},
    {"cases/*/tomas_predicted", JsonKind::kObject, false},
    {"cases/*/tomas_predicted/porosity", JsonKind::kNumber},
    {"cases/*/tomas_predicted/b_min", JsonKind::kNumber},
    {"cases/*/tomas_predicted/t76", JsonKind::kNumber},
    {"cases/*/tomas_predicted/v_st", JsonKind::kNumber},
    {"cases/*/tomas_predicted/mass_flow", JsonKind::kNumber},
    {"bmin", JsonKind::kArray},
    {"bmin/*", JsonKind::kObject},
    {"bmin/*/name", JsonKind::kString},
    {"bmin/*/b_min_over_b", JsonKind::kNumber},
    {"bmin/*/bracket", JsonKind::kPair},
    {"bmin/*/runs", JsonKind::kArray},
    {"bmin/*/cohesion_energy_density", JsonKind::kNumber, false},
    {"bmin/*/paper_b_min_over_b", JsonKind::kNumber, false},
    {"bmin/*/paper_cohesion_energy_density", JsonKind::kNumber, false},
    {"bmin/*/group", JsonKind::kString, false},
    {"bmin/*/label", JsonKind::kString, false},
    {"fill_checks", JsonKind::kArray, false},
    {"fill_checks/*", JsonKind::kObject},
    {"fill_checks/*/name", JsonKind::kString},
    {"fill_checks/*/same_bracket", JsonKind::kBool},
    {"fill_checks/*/particle_steps_short_fill", JsonKind::kNumber},
    {"fill_checks/*/particle_steps_full_fill", JsonKind::kNumber},
    {"fill_checks/*/fill_height_factor", JsonKind::kNumber},
    {"fill_checks/*/points", JsonKind::kArray},
    {"fill_checks/*/points/*/outlet_diameter", JsonKind::kNumber},
    {"fill_checks/*/points/*/arched_short_fill", JsonKind::kBool},
    {"fill_checks/*/points/*/arched_full_fill", JsonKind::kBool},
    {"speed_vs_error", JsonKind::kObject, false},
    {"speed_vs_error/reference", JsonKind::kString},
    {"speed_vs_error/recommendation", JsonKind::kString},
    {"speed_vs_error/tolerance", JsonKind::kNumber},
    {"speed_vs_error/rows", JsonKind::kArray},
    {"speed_vs_error/rows/*/name", JsonKind::kString},
    {"speed_vs_error/rows/*/comparable", JsonKind::kBool},
    {"speed_vs_error/rows/*/wall_time_s", JsonKind::kNumber},
    {"speed_vs_error/rows/*/particle_steps", JsonKind::kNumber},
    // Read by the shear-test sections (shear_test_report.cpp): the lists it indexes by position.
    {"shear_tests", JsonKind::kArray, false},
    {"shear_tests/*", JsonKind::kObject},
    {"shear_tests/*/name", JsonKind::kString},
    {"shear_tests/*/dir", JsonKind::kString},
    {"shear_tests/*/verdict", JsonKind::kString, false},
    {"shear_tests/*/levels", JsonKind::kArray},
    {"shear_tests/*/levels/*", JsonKind::kObject},
    {"shear_tests/*/levels/*/sigma_pre", JsonKind::kNumber},
    {"shear_tests/*/levels/*/tau_pre", JsonKind::kNumber},
    {"shear_tests/*/levels/*/failure", JsonKind::kArray},
    {"shear_tests/*/levels/*/failure/*", JsonKind::kPair},
    {"shear_tests/*/warnings", JsonKind::kArray, false},
};

// The paper's Table 2: from the case (paper_b_min_over_b), else by case name for study files that
// predate that key (k1, k2, k3 are Table 1's cohesion levels).
double PaperBminOverB(const json& c) {
  if (c.contains("paper_b_min_over_b")) return c.at("paper_b_min_over_b").get<double>();
  const std::string name = c.at("name").get<std::string>();
  if (name == "k1") return 0.075;
  if (name == "k2") return 0.080;
  if (name == "k3") return 0.730;
  return -1.0;
}

const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};

std::string Num(double v, int digits = 4) { return fmt::format("{:.{}g}", v, digits); }

std::string RelativeTo(const std::string& path, const std::string& base) {
  return fs::relative(fs::path(path), fs::path(base)).generic_string();
}

// What the DEM / predicted column is and is not: Eq. (1)'s drag term holds d and the porosity, so
// the ratio at this study's d is not the paper's "DEM faster than Eq. (1)" at its d = 0.5 mm.
std::string PredictionCaption(double diameter) {
  return fmt::format(
      "Steady outlet velocity and mass flow of the DEM against Eq. (1): fitted (t76, b_min free) "
      "and predicted without fitting (b_min from the case's outlet reduction, t76 from geometry "
      "and drag, the run's outlet porosity). DEM / predicted is the DEM's steady outlet velocity "
      "over that prediction at this study's particle diameter d = {:.3g} mm and each run's "
      "porosity. It is not a measurement of the paper's statement that the DEM is faster than "
      "Eq. (1): that comparison holds the paper's d = 0.5 mm and porosity, and the ratio "
      "measures it only for a study run at those.",
      1e3 * diameter);
}

// DEM against Eq. (1) fitted and predicted without fitting (the paper's Fig. 4 comparison, at this
// study's d [m]).
void AddPredictionSection(HtmlReport& report, const std::vector<json>& cases, const Plot& predicted,
                          double diameter) {
  Table t{
      PredictionCaption(diameter),
      "study.json (cases: v_outlet_steady, mass_flow_steady, tomas_fit, tomas_predicted)",
      {"case", "v_st DEM [m/s]", "v_st Eq. 1 fitted", "v_st Eq. 1 predicted", "DEM / predicted",
       "mass flow DEM [g/s]", "mass flow predicted [g/s]", "t76 fitted [ms]", "t76 predicted [ms]"},
      {}};
  for (const json& c : cases) {
    const json& fit = c.at("tomas_fit");
    const bool has_pred = c.contains("tomas_predicted");
    const bool steady = !c.at("arched").get<bool>() && c.at("v_outlet_steady").get<double>() > 0;
    const json none = json::object();
    const json& pr = has_pred ? c.at("tomas_predicted") : none;
    t.rows.push_back(
        {c.at("name").get<std::string>(),
         steady ? Num(c.at("v_outlet_steady").get<double>(), 3) : "no stationary window",
         fit.contains("v_st") ? Num(fit.at("v_st").get<double>(), 3) : "no fit",
         has_pred ? Num(pr.at("v_st").get<double>(), 3) : "no outlet reduction",
         has_pred && steady ? Num(pr.at("dem_over_predicted_v_st").get<double>(), 3) : "-",
         steady ? Num(1e3 * c.at("mass_flow_steady").get<double>(), 3) : "-",
         has_pred ? Num(1e3 * pr.at("mass_flow").get<double>(), 3) : "-",
         fit.contains("t76") ? Num(1e3 * fit.at("t76").get<double>(), 3) : "no fit",
         has_pred ? Num(1e3 * pr.at("t76").get<double>(), 3) : "-"});
  }
  report.AddTable(t);
  if (!predicted.series.empty())
    report.AddFigure(RenderSvg(predicted, "spr"),
                     "DEM outlet velocity (points) and Eq. (1) predicted without any fit (dashed): "
                     "b_min from the "
                     "outlet reduction, t76 = 1/sqrt(K^2 + C A) from geometry and drag.",
                     "each run's timeseries.csv; study.json (tomas_predicted)");
}

// What a Table 2 row's level is, in words, from its group (the groups of studies/paper.toml): a
// reader sees what each reading of Table 1 is, not the study file's short name for it.
std::string ReadingOfGroup(const std::string& group) {
  if (group == "floor") return "no cohesion (the geometric floor)";
  if (group == "literal") return "Table 1 at 3 GPa, rescaled";
  if (group == "calibrated") return "calibrated";
  if (group == "scaled") return "scaled from calibrated k3 by Table 1's ratios";
  return group;
}

std::string Reading(const json& c) {
  const std::string words = ReadingOfGroup(c.value("group", "")), label = c.value("label", "");
  if (words.empty()) return label.empty() ? "-" : label;
  return label.empty() || label == words ? words : words + ": " + label;
}

// The pull-off Bond number Bo_po = F_po / W of a particle pair (models.md section 8): sjkr holds
// two touching spheres at delta_eq = (3 pi k sqrt(R*) / (2 Y*))^2, where the contact carries
// F_po = k 2 pi R* delta_eq; W = rho g (4/3) pi R^3. The scene's particle material and mean
// diameter; k [J/m^3].
double PullOffBondNumber(const hopper::HopperScene& scene, double k) {
  const dem::Material& m = scene.materials.at(scene.MaterialIndex(scene.particles.material));
  const double radius = 0.5 * scene.particles.MeanDiameter();
  const double r_eff = 0.5 * radius;  // R* of two equal spheres
  const double y_eff = dem::EffectiveYoungsModulus(m, m);
  const double delta_eq = std::pow(3.0 * kPi * k * std::sqrt(r_eff) / (2.0 * y_eff), 2);
  const double pull_off = k * 2.0 * kPi * r_eff * delta_eq;
  const double weight = m.density * kStandardGravity * 4.0 / 3.0 * kPi * std::pow(radius, 3);
  return pull_off / weight;
}

// Two significant digits, whole numbers from 10 on (31, 233, 0.88, 7e-09).
std::string BondCell(double bond) {
  if (!(bond > 0)) return "0";
  return bond >= 10 ? fmt::format("{:.0f}", bond) : Num(bond, 2);
}

// Table 1's cohesion levels by their printed k [J/m^3].
std::string Table1LevelName(double paper_k) {
  if (paper_k == 0.2e6) return "k1";
  if (paper_k == 1.0e6) return "k2";
  if (paper_k == 3.3e6) return "k3";
  return "k = " + Num(paper_k, 3);
}

// The paper's b_min/b beside a row; a calibrated level's is its calibration target, so agreeing
// with it is by construction (the cell says so where the number stands).
std::string PaperCell(const json& c, double paper) {
  if (paper < 0) return "-";
  if (c.value("group", "") == "calibrated") return Num(paper, 3) + " (its calibration target)";
  return Num(paper, 3);
}

// Table 2's caption: the k-section's bracket, and with several seeds per outlet the fitted
// probability of arching (arching_report.hpp).
std::string Table2Caption(bool probabilistic) {
  std::string caption =
      "b_min/b from the outlet reduction (k-section at constant half-angle, with its bracket), "
      "from the TOMAS fit, from Jenike, and the paper's published values. 'floor' is the "
      "non-cohesive case: the geometric limit below which no cohesion level can be resolved. "
      "'reading of Table 1' says what each level is; Bo_po is the pull-off Bond number of the "
      "row's k and material (sjkr's pull-off force over the particle weight, models.md section "
      "8).";
  if (probabilistic)
    caption +=
        " Each evaluated outlet was run with several fill seeds: b50/b is the outlet at which "
        "half the fills arch, from P(arch | b') fitted by maximum likelihood, with its interval; "
        "b90-b10 spans the outlets at which 90 % and 10 % of the fills arch; 'outlets bracket' "
        "is the reduction's bracket of outlets. '-' in these columns: no probability was fitted "
        "for the case (one seed per outlet, or no outlet reduction).";
  return caption;
}

// One row of Table 2 with the paper's k and b_min/b it stands for (< 0: none), so that the
// as-printed reading of that k can be put beside it.
struct Table2Row {
  double paper_k = -1;
  double paper_b_min_over_b = -1;
  std::vector<std::string> cells;
};

double PaperKOf(const json& c) {
  return c.contains("paper_cohesion_energy_density")
             ? c.at("paper_cohesion_energy_density").get<double>()
             : -1.0;
}

// The row of Table 1 as printed (E = 3000 GPa, d = 0.5 mm: hopper::PaperScene) at `paper_k`: not
// run, its Bo_po computed from that material.
Table2Row AsPrintedRow(double paper_k, double paper_b_min_over_b) {
  const double bond = PullOffBondNumber(hopper::PaperScene(), paper_k);
  return {paper_k,
          paper_b_min_over_b,
          {Table1LevelName(paper_k) + " as printed", "Table 1 as printed (E = 3000 GPa)", "not run",
           Num(paper_k, 3), BondCell(bond), "not run", "-", "-", "-", "-", "0", "-", "-",
           paper_b_min_over_b >= 0 ? Num(paper_b_min_over_b, 3) : "-"}};
}

// Before the first row of each paper k, the row of Table 1 as printed at that k.
std::vector<Table2Row> WithAsPrintedRows(const std::vector<Table2Row>& rows) {
  std::vector<Table2Row> out;
  std::vector<double> shown;
  for (const Table2Row& r : rows) {
    if (r.paper_k > 0 && std::find(shown.begin(), shown.end(), r.paper_k) == shown.end()) {
      shown.push_back(r.paper_k);
      out.push_back(AsPrintedRow(r.paper_k, r.paper_b_min_over_b));
    }
    out.push_back(r);
  }
  return out;
}

// What the rows of Table 2 read besides the "bmin" elements: the cases (their TOMAS fits), the
// scenes (Bo_po of each row's material) and the shear tests (Jenike's b_min).
struct Table2Sources {
  const json& study;
  const std::vector<json>& cases;
  const hopper::HopperScene& base;
  const std::map<std::string, hopper::HopperScene>& scenes;

  std::string FitOf(const std::string& name) const {
    for (const json& c : cases)
      if (c.at("name") == name)
        return c.at("tomas_fit").contains("b_min_over_b")
                   ? Num(c.at("tomas_fit").at("b_min_over_b").get<double>(), 3)
                   : "no fit";
    return "not discharged";
  }
  // Bo_po of k [J/m^3] with the case's own scene where the study file gives it, else the base
  // scene's material (a case from another study file, as the b/d = 40 floor, which has k = 0).
  std::string BondOf(const std::string& name, double k) const {
    const auto it = scenes.find(name);
    return BondCell(PullOffBondNumber(it == scenes.end() ? base : it->second, k));
  }
};

std::string PaperKCell(const json& c) {
  return c.contains("paper_cohesion_energy_density")
             ? Num(c.at("paper_cohesion_energy_density").get<double>(), 3)
             : std::string("-");
}

// What each reading of Table 1 in the table is, said once under it; only the readings present.
std::string ReadingsNote(const std::vector<Table2Row>& rows) {
  auto has = [&](const std::string& reading) {
    return std::any_of(rows.begin(), rows.end(),
                       [&](const Table2Row& r) { return r.cells[1].rfind(reading, 0) == 0; });
  };
  std::string note;
  if (has("Table 1 as printed"))
    note += fmt::format(
        "Table 1 as printed (E = 3000 GPa, G = 1064 GPa, d = 0.5 mm) is not run: its Bo_po is {} "
        "even at k3, so sjkr's pull-off force is a negligible fraction of the particle weight and "
        "the printed levels would show no cohesion at all. ",
        BondCell(PullOffBondNumber(hopper::PaperScene(), 3.3e6)));
  if (has("Table 1 at 3 GPa, rescaled"))
    note +=
        "Table 1 at 3 GPa, rescaled: the printed moduli read as 3 GPa, and k rescaled to this "
        "hopper's E and d, k (E_red/E)^(2/3) (R_red/R)^(1/3), so that Bo_po is that reading's. ";
  if (has("calibrated"))
    note +=
        "Calibrated: k was chosen (silo calibrate cohesion) so that half the fills arch at the "
        "paper's b_min/b, so its b50/b meets the paper's value by construction: the agreement is "
        "not a test of the model, and its interval is the seed scatter of the runs (with one run "
        "per outlet, the bracket is the search's resolution). ";
  if (has("scaled from calibrated k3"))
    note +=
        "Scaled from calibrated k3 by Table 1's ratios (0.2 : 1 : 3.3): not calibrated; the "
        "paper's values beside them are not targets. ";
  return note;
}

// The row of one "bmin" element.
Table2Row BminRow(const json& bm, const ArchingCase& a, const std::string& b50_header,
                  const Table2Sources& from) {
  const std::string name = bm.at("name").get<std::string>();
  const bool has_k = bm.contains("cohesion_energy_density");
  const double k = has_k ? bm.at("cohesion_energy_density").get<double>() : 0.0;
  return {
      PaperKOf(bm),
      a.paper,
      {name, Reading(bm), has_k ? Num(k, 3) : "-", PaperKCell(bm),
       has_k ? from.BondOf(name, k) : "-", Num(bm.at("b_min_over_b").get<double>(), 3),
       fmt::format("[{}, {}]", Num(bm.at("bracket").at(0).get<double>(), 3),
                   Num(bm.at("bracket").at(1).get<double>(), 3)),
       B50Cell(a, b50_header), SpreadCell(a), SeedsCell(a), DemRunsCell(a, bm.at("runs").size()),
       from.FitOf(name), JenikeBminCell(from.study, name), PaperCell(bm, a.paper)}};
}

// The row of a discharged case without an outlet reduction.
Table2Row DischargeOnlyRow(const json& c, const Table2Sources& from) {
  const std::string name = c.at("name").get<std::string>();
  const double k = c.at("cohesion_energy_density").get<double>(), paper = PaperBminOverB(c);
  return {
      PaperKOf(c),
      paper,
      {name, Reading(c), Num(k, 3), PaperKCell(c), from.BondOf(name, k), "not studied", "-", "-",
       "-", "-", "0", from.FitOf(name), JenikeBminCell(from.study, name), PaperCell(c, paper)}};
}

// Table 2 with every outlet-reduction case (and discharged cases without one), grouped by reading,
// each Table 1 level led by its as-printed reading.
void AddTable2(HtmlReport& report, const json& study, const std::vector<json>& cases,
               const hopper::HopperScene& base,
               const std::map<std::string, hopper::HopperScene>& scenes) {
  report.AddSection("Minimum outlet b_min/b (paper Table 2)");
  std::vector<ArchingCase> arching;
  for (const json& bm : study.at("bmin"))
    arching.push_back(ReadArchingCase(bm, PaperBminOverB(bm)));
  const bool probabilistic = AnyProbability(arching);
  const std::string b50_header = B50Header(arching);
  Table t2{Table2Caption(probabilistic),
           "study.json (bmin, cases: tomas_fit); paper Tables 1 and 2",
           {"case", "reading of Table 1", "k used [J/m^3]", "paper k [J/m^3]", "Bo_po",
            "outlet reduction", probabilistic ? "outlets bracket" : "bracket", b50_header,
            "b90-b10", "seeds per outlet", "DEM runs", "TOMAS fit", "Jenike", "paper"},
           {}};
  const Table2Sources from{study, cases, base, scenes};
  std::vector<Table2Row> rows;
  std::vector<std::string> listed;
  for (std::size_t i = 0; i < arching.size(); ++i) {
    rows.push_back(BminRow(study.at("bmin")[i], arching[i], b50_header, from));
    listed.push_back(arching[i].name);
  }
  for (const json& c : cases)
    if (std::find(listed.begin(), listed.end(), c.at("name").get<std::string>()) == listed.end())
      rows.push_back(DischargeOnlyRow(c, from));
  if (rows.empty()) {  // no outlet reduction and no discharge: nothing for Table 2
    report.AddNote("This study has no outlet reduction and no discharged case: no Table 2.");
    return;
  }
  rows = WithAsPrintedRows(rows);
  for (const Table2Row& r : rows) t2.rows.push_back(r.cells);
  report.AddTable(t2);
  if (const std::string note = ReadingsNote(rows); !note.empty())
    report.AddParagraph("What each reading of Table 1 is: " + note);
  // An element with a probability repeats its fit note in "note": the probability paragraph
  // (AddArchingNotes) says it once.
  std::string notes;
  for (std::size_t i = 0; i < arching.size(); ++i) {
    const json& bm = study.at("bmin")[i];
    if (arching[i].probability || !bm.contains("note") || !bm.at("note").is_string()) continue;
    notes += fmt::format("{}: {}. ", arching[i].name, bm.at("note").get<std::string>());
  }
  if (!notes.empty()) report.AddParagraph("How each bracket was found: " + notes);
  AddArchingNotes(report, arching);
  AddArchingFigures(report, arching);
  AddVerdictSensitivity(report, arching);
  if (!study.contains("fill_checks")) return;
  for (const json& fc : study.at("fill_checks")) {
    Table t{fmt::format("The short-fill rule checked on case {}: every outlet its reduction "
                        "evaluated, run again with "
                        "the case's full fill. {} ({:.3g} against {:.3g} particle-steps).",
                        fc.at("name").get<std::string>(),
                        fc.at("same_bracket").get<bool>()
                            ? "Every outcome agrees: the full fill gives the same bracket"
                            : "Some outcomes differ: the brackets are not the same",
                        fc.at("particle_steps_short_fill").get<double>(),
                        fc.at("particle_steps_full_fill").get<double>()),
            "study.json (fill_checks)",
            {"outlet [mm]",
             fmt::format("short fill ({} b')", Num(fc.at("fill_height_factor").get<double>(), 3)),
             "full fill"},
            {}};
    for (const json& p : fc.at("points"))
      t.rows.push_back({Num(1e3 * p.at("outlet_diameter").get<double>(), 4),
                        p.at("arched_short_fill").get<bool>() ? "arches" : "flows",
                        p.at("arched_full_fill").get<bool>() ? "arches" : "flows"});
    report.AddTable(t);
  }
}

void AddSpeedVsError(HtmlReport& report, const json& sve, const std::string& source) {
  report.AddSection("Speed against error");
  Table t{
      fmt::format(
          "Each case against the reference case '{}': relative errors of the steady mass flow, the "
          "steady "
          "outlet velocity and the fitted t76, and |b_min - b_min,ref|/b; cost as wall time and "
          "particle-steps.",
          sve.at("reference").get<std::string>()),
      source,
      {"case", "wall time [s]", "particle-steps", "mass flow", "v_outlet", "t76", "b_min/b",
       "worst"},
      {}};
  Plot pareto{
      "Worst error against cost", "wall time [s]", "worst relative error [%]", {}, std::nullopt};
  pareto.log_x = true;
  int ci = 0;
  for (const json& r : sve.at("rows")) {
    const bool ok = r.at("comparable").get<bool>();
    auto pct = [&](const char* key) {
      return ok ? fmt::format("{:.2f} %", 100 * r.at(key).get<double>())
                : std::string("not comparable");
    };
    t.rows.push_back({r.at("name").get<std::string>(), Num(r.at("wall_time_s").get<double>(), 3),
                      Num(r.at("particle_steps").get<double>(), 3), pct("error_mass_flow"),
                      pct("error_v_outlet"), pct("error_t76"), pct("error_b_min_over_b"),
                      pct("worst_error")});
    if (ok && r.at("wall_time_s").get<double>() > 0)
      pareto.series.push_back({r.at("name").get<std::string>(),
                               {r.at("wall_time_s").get<double>()},
                               {100 * r.at("worst_error").get<double>()},
                               SeriesStyle::kPoints,
                               kColors[ci++ % 6],
                               false});
  }
  report.AddTable(t);
  if (!pareto.series.empty())
    report.AddFigure(RenderSvg(pareto, "sp"),
                     "Pareto plot: each case's worst error against its wall time (the reference "
                     "sits at zero error).",
                     source);
  report.AddParagraph("Recommendation (within the stated tolerance of " +
                      fmt::format("{:.0f} %", 100 * sve.at("tolerance").get<double>()) +
                      "): " + sve.at("recommendation").get<std::string>() + ".");
}

// Each case's scene: the base scene with the case's overrides, from the study file (empty when the
// study file moved or changed: the run reports then use the scene files named in summary.json).
std::map<std::string, hopper::HopperScene> CaseScenes(const std::string& study_file) {
  std::map<std::string, hopper::HopperScene> scenes;
  try {
    const studies::Study definition = studies::ReadStudy(study_file);
    for (const studies::StudyCase& c : definition.cases)
      scenes[c.name] = studies::ApplyCase(definition.base, c);
  } catch (const Error&) {
  }
  return scenes;
}

// Every case's own run report, with its case's scene so that its TOMAS fit is the study's.
void WriteCaseRunReports(const std::vector<json>& cases,
                         const std::map<std::string, hopper::HopperScene>& scenes,
                         const std::string& study_file) {
  for (const json& c : cases) {
    const std::string run = c.at("run_dir").get<std::string>(),
                      name = c.at("name").get<std::string>();
    const auto it = scenes.find(name);
    WriteRunReport(run, run + "/report.html", it == scenes.end() ? nullptr : &it->second,
                   "case " + name + " of " + study_file);
  }
}

void AddSteadyTable(HtmlReport& report, const std::vector<json>& cases, double b,
                    const std::string& out_dir) {
  report.AddSection("Steady discharge of each case");
  Table steady{
      "Steady values over each run's stationary window, the bulk values over 20-70 % of the "
      "discharged mass "
      "(defined also for bursty flow without a stationary window), and the TOMAS fit.",
      "study.json (from each run's summary.json and timeseries.csv)",
      {"case", "k [J/m^3]", "v_outlet [m/s]", "mass flow [g/s]", "v_outlet bulk [m/s]",
       "mass flow bulk [g/s]", "outlet porosity", "t76 measured [ms]", "t76 fitted [ms]",
       "b_min/b fitted", "wall time [s]", "particle-steps/s", "run report"},
      {}};
  for (const json& c : cases) {
    const bool arched = c.at("arched").get<bool>();
    const json& fit = c.at("tomas_fit");
    const bool fitted = fit.contains("t76");
    const bool has_steady = !arched && c.at("v_outlet_steady").get<double>() > 0;
    const std::string none = arched ? "arched" : "no stationary window";
    steady.rows.push_back(
        {c.at("name").get<std::string>(), Num(c.at("cohesion_energy_density").get<double>()),
         has_steady ? Num(c.at("v_outlet_steady").get<double>()) : none,
         has_steady ? Num(1e3 * c.at("mass_flow_steady").get<double>()) : none,
         c.value("mass_flow_bulk", 0.0) > 0 ? Num(c.at("v_outlet_bulk").get<double>(), 3) : "-",
         c.value("mass_flow_bulk", 0.0) > 0 ? Num(1e3 * c.at("mass_flow_bulk").get<double>(), 3)
                                            : "-",
         has_steady ? Num(c.at("outlet_porosity").get<double>(), 3) : none,
         has_steady ? Num(1e3 * c.at("t76_measured").get<double>()) : none,
         fitted ? fmt::format("{} +- {}", Num(1e3 * fit.at("t76").get<double>()),
                              Num(1e3 * fit.at("t76_stderr").get<double>(), 2))
                : "no fit",
         fitted ? fmt::format("{} +- {}", Num(fit.at("b_min_over_b").get<double>(), 3),
                              Num(fit.at("b_min_stderr").get<double>() / b, 2))
                : "no fit",
         Num(c.at("wall_time_s").get<double>(), 3),
         Num(c.at("particle_steps_per_second").get<double>(), 3),
         RelativeTo(c.at("run_dir").get<std::string>() + "/report.html", out_dir)});
  }
  report.AddTable(steady);
}

// Figs. 4, 7, 8 and the DEM against Eq. (1) predicted without fitting, from each run's files.
void AddTimeSeriesSections(HtmlReport& report, const std::vector<json>& cases,
                           const hopper::HopperScene& base,
                           const std::map<std::string, hopper::HopperScene>& case_scenes) {
  report.AddSection("Outlet velocity over time (paper Fig. 4)");
  Plot velocity{
      "Outlet velocity for each cohesion level", "t [s]", "v outlet [m/s]", {}, std::nullopt};
  Plot massflow{"Mass flow through the outlet", "t [s]", "mass flow [g/s]", {}, std::nullopt};
  Plot radial{
      "Radial profile of the axial outlet velocity", "r [mm]", "v axial [m/s]", {}, std::nullopt};
  Plot predicted{"Outlet velocity against Eq. (1) predicted without fitting",
                 "t [s]",
                 "v outlet [m/s]",
                 {},
                 std::nullopt};
  int color = 0;
  for (const json& c : cases) {
    const std::string name = c.at("name").get<std::string>();
    const std::string run = c.at("run_dir").get<std::string>();
    const std::string hue = kColors[color++ % 6];
    const CsvTable ts = CsvTable::Read(run + "/timeseries.csv");
    Series dem{
        name + " DEM", ts.ColumnValues("t"), ts.ColumnValues("v_outlet"), SeriesStyle::kPoints, hue,
        false};
    Series mf{name, ts.ColumnValues("t"), ts.ColumnValues("mass_flow"), SeriesStyle::kLines, hue,
              false};
    for (double& v : mf.y) v *= 1e3;
    velocity.series.push_back(dem);
    massflow.series.push_back(mf);
    const json& fit = c.at("tomas_fit");
    if (fit.contains("t76")) {
      hopper::HopperScene scene = base;
      scene.particle_particle.cohesion_energy_density =
          c.at("cohesion_energy_density").get<double>();
      if (const auto it = case_scenes.find(name); it != case_scenes.end()) scene = it->second;
      tomas::OutflowParameters p = hopper::TomasParametersOf(
          scene, std::clamp(c.at("outlet_porosity").get<double>(), 0.3, 0.95));
      p.b_min = fit.at("b_min").get<double>();
      p.t76 = fit.at("t76").get<double>();
      const tomas::RateEquation eq = tomas::BuildRateEquation(p);
      Series curve{name + " TOMAS fit", {}, {}, SeriesStyle::kLines, hue, true};
      const double t_end = dem.x.empty() ? 0.0 : dem.x.back();
      for (int i = 0; i <= 200; ++i) {
        const double t = t_end * i / 200.0;
        curve.x.push_back(t);
        curve.y.push_back(eq.A > 0 ? tomas::TomasVelocity(t, eq.A, eq.K, 1.0 / *p.t76) : 0.0);
      }
      velocity.series.push_back(curve);
    }
    if (c.contains(
            "tomas_predicted")) {  // Eq. (1) without fitting: b_min from the outlet reduction
      const json& pr = c.at("tomas_predicted");
      tomas::OutflowParameters p = hopper::TomasParametersOf(base, pr.at("porosity").get<double>());
      p.b_min = pr.at("b_min").get<double>();
      const tomas::RateEquation eq = tomas::BuildRateEquation(p);
      Series curve{name + " Eq. (1) predicted", {}, {}, SeriesStyle::kLines, hue, true};
      const double t_end = dem.x.empty() ? 0.0 : dem.x.back();
      const double rate =
          1.0 / pr.at("t76").get<double>();  // 1/t76 = sqrt(K^2 + C A), from Predict
      for (int i = 0; i <= 200 && eq.A > 0; ++i) {
        const double t = t_end * i / 200.0;
        curve.x.push_back(t);
        curve.y.push_back(tomas::TomasVelocity(t, eq.A, eq.K, rate));
      }
      predicted.series.push_back(curve);
      predicted.series.push_back(
          Series{name + " DEM", dem.x, dem.y, SeriesStyle::kPoints, hue, false});
    }
    if (fs::exists(run + "/radial_profile.csv")) {
      const CsvTable rp = CsvTable::Read(run + "/radial_profile.csv");
      if (!rp.rows.empty()) {
        Series s{
            name, rp.ColumnValues("r"), rp.ColumnValues("v_axial"), SeriesStyle::kLinesPoints, hue,
            false};
        for (double& r : s.x) r *= 1e3;
        radial.series.push_back(s);
      }
    }
  }
  report.AddFigure(
      RenderSvg(velocity, "sv"),
      "Mean axial velocity of the particles in the outlet zone (points) and the TOMAS curve "
      "fitted to each (dashed).",
      "each run's timeseries.csv (t, v_outlet); fits from study.json (tomas_fit)");
  AddPredictionSection(report, cases, predicted, base.particles.MeanDiameter());
  report.AddSection("Mass flow over time (paper Fig. 8)");
  report.AddFigure(RenderSvg(massflow, "sm"),
                   "Mass flow through the outlet plane, each particle counted once.",
                   "each run's timeseries.csv (t, mass_flow)");
  report.AddSection("Radial profile of the outlet velocity (paper Fig. 7)");
  if (radial.series.empty())
    report.AddNote("No case reached a stationary window, so there is no radial profile.");
  else
    report.AddFigure(RenderSvg(radial, "sr"),
                     "Axial outlet velocity over the radius, averaged over each stationary window.",
                     "each run's radial_profile.csv");
}

// Fig. 1: force-displacement curves of the cohesion levels (contact_curve.csv, written by the
// study).
void AddContactCurveSection(HtmlReport& report, const std::string& dir) {
  report.AddSection("Force-displacement curves (paper Fig. 1)");
  const std::string curve_path = dir + "/contact_curve.csv";
  if (!fs::exists(curve_path)) {
    report.AddNote(
        "contact_curve.csv is missing from the study folder (written by silo study since version "
        "0.1.0).");
  } else {
    const CsvTable cc = CsvTable::Read(curve_path);
    const auto k = cc.ColumnValues("cohesion"), branch = cc.ColumnValues("branch");
    const auto overlap = cc.ColumnValues("overlap"), force = cc.ColumnValues("normal_force");
    std::vector<double> levels;
    for (double v : k)
      if (std::find(levels.begin(), levels.end(), v) == levels.end()) levels.push_back(v);
    Plot fd{"Normal force of a two-sphere contact, loading and unloading",
            "overlap [um]",
            "normal force [mN]",
            {},
            std::nullopt};
    int ci = 0;
    for (double level : levels) {
      const std::string hue = kColors[ci++ % 6];
      for (int br = 0; br < 2; ++br) {
        Series s{fmt::format("k = {} J/m^3 {}", Num(level, 3), br == 0 ? "loading" : "unloading"),
                 {},
                 {},
                 SeriesStyle::kLines,
                 hue,
                 br == 1};
        for (std::size_t i = 0; i < k.size(); ++i)
          if (k[i] == level && int(branch[i]) == br) {
            s.x.push_back(overlap[i] * 1e6);
            s.y.push_back(force[i] * 1e3);
          }
        fd.series.push_back(s);
      }
    }
    fd.zero_line = true;
    report.AddFigure(
        RenderSvg(fd, "sf"),
        "Hertz + Tsuji damping + sjkr cohesion for the study's particle material: the cohesion "
        "lowers the "
        "force by k A on loading and holds the contact in tension on unloading.",
        "contact_curve.csv (cohesion, branch, overlap, normal_force), written by silo study");
  }
}

// The study's own [speed_vs_error], else the one scripts/demo --full writes into speed_vs_error/.
void AddSpeedVsErrorPart(HtmlReport& report, const json& study, const std::string& dir) {
  if (study.contains("speed_vs_error")) {
    AddSpeedVsError(report, study.at("speed_vs_error"), "study.json (speed_vs_error)");
  } else if (fs::exists(dir + "/speed_vs_error/study.json")) {
    const std::string file = dir + "/speed_vs_error/study.json";
    const json sve_study = ReadJsonFile(file);
    RequireJsonShape(sve_study, kStudyShape, file);
    report.AddParagraph(
        fmt::format("The speed-against-error study {} (study file {}, run by scripts/demo --full) "
                    "measured at the strong cohesion level:",
                    sve_study.at("study").get<std::string>(), sve_study.value("study_file", "?")));
    if (sve_study.contains("speed_vs_error"))
      AddSpeedVsError(report, sve_study.at("speed_vs_error"),
                      "speed_vs_error/study.json (speed_vs_error)");
  } else {
    report.AddNote(
        "This study has no [speed_vs_error] section and no speed_vs_error/ folder; "
        "scripts/demo --full adds studies/speed_vs_error_strong.toml, which measures what cheaper "
        "settings cost in accuracy at the strong cohesion level.");
  }
}

// The paper's floor at its own b/d = 40 (studies/floor_b40.toml, which scripts/demo --full runs
// into DIR/floor_b40/): its outlet-reduction cases join Table 2, beside the paper's k1 and k2.
void AddCompanionFloor(json& study, const std::string& dir) {
  const std::string path = dir + "/floor_b40/study.json";
  if (!fs::exists(path) || !study.contains("bmin")) return;
  const json floor = ReadJsonFile(path);
  RequireJsonShape(floor, kStudyShape, path);
  for (json bm : floor.value("bmin", json::array())) {
    bm["label"] =
        "the paper's b/d = 40 (d = 0.5 mm, floor_b40/study.json): beside the paper's k1 "
        "and k2, 0.075 and 0.080";
    bm["group"] = "floor at b/d = 40";
    study["bmin"].push_back(bm);
  }
}

// A study of only outlet reductions and shear tests (every case discharge = false) has no
// discharge to show: the sections that need one say so instead of failing on empty tables.
void AddNoDischargeNote(HtmlReport& report) {
  report.AddSection("Discharge");
  report.AddNote(
      "This study has no discharged case (each of its cases has discharge = false: it runs only "
      "outlet reductions or shear tests), so there is no steady-discharge table, no outlet "
      "velocity or mass flow over time, no radial profile and no comparison with Eq. (1).");
}

// Where a file study.json names is now: as recorded (absolute, or relative to where the report
// runs), else relative to a folder above the study folder (silo study records the scene relative to
// the folder it ran in, usually one above its --out). Refused with the key when neither has it.
std::string ResolveRecordedFile(const std::string& recorded, const std::string& dir,
                                const std::string& file, const std::string& key) {
  if (fs::exists(recorded)) return recorded;
  if (fs::path(recorded).is_relative())
    for (fs::path up = fs::absolute(dir).lexically_normal(); up.has_relative_path();
         up = up.parent_path())
      if (fs::exists(up / recorded)) return (up / recorded).string();
  throw InputError({file, 0}, key, recorded,
                   "no such file, as recorded or below a folder above the study folder " + dir);
}

// A run or test folder study.json names, resolved against the study folder: silo study writes
// them into its own runs/ and shear_tests/, so the folder of the same name there is the one,
// wherever the study folder is now. A copied or moved study folder thus reports its own runs and
// never writes report.html into the folder it was copied from.
std::string ResolveStudyFolder(const std::string& recorded, const std::string& dir,
                               const char* subfolder, const std::string& file,
                               const std::string& key) {
  const fs::path here = fs::path(dir) / subfolder / fs::path(recorded).filename();
  if (fs::is_directory(here)) return here.string();
  throw InputError({file, 0}, key, recorded,
                   fmt::format("the study folder {} has no {}/{}: a study folder moved or copied "
                               "without its {}?",
                               dir, subfolder, fs::path(recorded).filename().string(), subfolder));
}

// Every path in study.json resolved against the study folder (see the two functions above).
void ResolveStudyPaths(json& study, const std::string& dir, const std::string& file) {
  study["scene"] = ResolveRecordedFile(study.at("scene").get<std::string>(), dir, file, "scene");
  if (study.contains("study_file")) {  // only for the case overrides: a missing one is no error
    try {
      study["study_file"] =
          ResolveRecordedFile(study.at("study_file").get<std::string>(), dir, file, "study_file");
    } catch (const InputError&) {
    }
  }
  json& cases = study.at("cases");
  for (std::size_t i = 0; i < cases.size(); ++i)
    cases[i]["run_dir"] = ResolveStudyFolder(cases[i].at("run_dir").get<std::string>(), dir, "runs",
                                             file, fmt::format("cases[{}].run_dir", i));
  if (!study.contains("shear_tests")) return;
  json& tests = study.at("shear_tests");
  for (std::size_t i = 0; i < tests.size(); ++i)
    tests[i]["dir"] = ResolveStudyFolder(tests[i].at("dir").get<std::string>(), dir, "shear_tests",
                                         file, fmt::format("shear_tests[{}].dir", i));
}

// study.json of `dir`, parsed and checked against the shape the sections read.
json ReadStudyJson(const std::string& study_json) {
  json study = ReadJsonFile(study_json);
  RequireJsonShape(study, kStudyShape, study_json);
  return study;
}

}  // namespace

void WriteStudyReport(const std::string& dir, const std::string& html_path) {
  const std::string study_json = dir + "/study.json";
  if (!fs::exists(study_json))
    throw Error("silo report: " + study_json + " not found (not a study folder)");
  json study = ReadStudyJson(study_json);
  ResolveStudyPaths(study, dir, study_json);
  AddCompanionFloor(study, dir);
  const std::string scene_path = study.at("scene").get<std::string>();
  const hopper::HopperScene base = hopper::ReadScene(scene_path);
  const std::string out_dir = fs::path(html_path).parent_path().string();
  const std::string study_file = study.value("study_file", "");
  const std::vector<json> cases(study.at("cases").begin(), study.at("cases").end());
  const std::map<std::string, hopper::HopperScene> case_scenes = CaseScenes(study_file);

  HtmlReport report("Study " + study.at("study").get<std::string>() +
                    ": cohesive hopper discharge");
  report.AddParagraph(fmt::format(
      "Study file {}; base scene {}. Each case is one DEM discharge of the base scene with the "
      "case's "
      "cohesion energy density; TOMAS (the paper's Eq. 1) is fitted to each outlet-velocity curve. "
      "Every number below comes from study.json and the run folders it names.",
      study.value("study_file", "?"), scene_path));
  // Each section reads the keys named beside it; a fault the shape check let through names them.
  if (cases.empty())
    AddNoDischargeNote(report);
  else
    ReadingJson(study_json, "cases", [&] {
      WriteCaseRunReports(cases, case_scenes, study_file);
      AddSteadyTable(report, cases, base.geometry.outlet_diameter, out_dir);
      AddTimeSeriesSections(report, cases, base, case_scenes);
    });
  AddContactCurveSection(report, dir);
  ReadingJson(study_json, "bmin", [&] { AddTable2(report, study, cases, base, case_scenes); });
  ReadingJson(study_json, "shear_tests", [&] { AddShearTestSection(report, study); });
  ReadingJson(study_json, "shear_speed_vs_error",
              [&] { AddShearSpeedVsErrorSection(report, study, dir); });
  ReadingJson(study_json, "speed_vs_error", [&] { AddSpeedVsErrorPart(report, study, dir); });
  std::vector<std::pair<std::string, std::string>> metadata = {
      {"study", study.at("study").get<std::string>()},
      {"DEM runs in this invocation", std::to_string(study.at("dem_runs").get<int>())},
      {"runs reused from the cache", std::to_string(study.at("cached_runs").get<int>())},
      {"study wall time [s]", Num(study.at("wall_time_s").get<double>(), 4)}};
  // Added to every fill seed (an independent replicate of the study); older files have none.
  if (study.contains("seed_offset"))
    metadata.emplace_back("fill seed offset", study.at("seed_offset").dump());
  metadata.emplace_back("silo", "0.1.0");
  report.AddMetadata(metadata, "study.json");
  report.Write(html_path);
}

}  // namespace silo::reports
