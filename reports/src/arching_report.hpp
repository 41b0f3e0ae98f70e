// The study report's part on the probability of arching (issue 33): each outlet of an outlet
// reduction is run with several fill seeds and the study fits P(arch | b') to the outcomes by
// maximum likelihood (calibration/arching_probability.hpp). This part gives Table 2's cells (b50/b
// with its interval, the b90-b10 spread, the seeds per outlet, the DEM runs), the notes under the
// table (the verdict rule, how each interval was found) and one figure per fitted case: the
// outcomes against b'/b, the fitted curve, the b50 interval and the paper's b_min/b. After them: a
// sentence per case on what running the undecided runs on from max_time to the cap changed, and a
// table of how b50 moves when the same runs are judged with other no-flow holds and observation
// windows ("verdict_sensitivity").
//
// Reads only the new keys of study.json's "bmin" elements ("probability", "outcomes",
// "verdict_rule", "seeds_per_outlet", "particle_steps", "max_time", "cap",
// "verdict_sensitivity"); an older element without them gives "-" cells and no figure. A malformed
// value does not stop the report: the case's cells say "could not be shown" and a note under the
// table says which key is wrong and why. A malformed "verdict_sensitivity" row (or "max_time",
// "cap") spoils only its own row (sentence), not the case's Table 2 cells.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "silo/reports/html_report.hpp"

namespace silo::reports {

struct ArchingOutcome {
  double outlet_over_b = 0;
  std::string outcome;      ///< what the run did by the cap: "arched" | "flowed" | "undecided"
  bool arched = false;      ///< the verdict after the undecided rule (what the fit used)
  std::string at_max_time;  ///< "outcome_at_max_time": the outcome at max_time; empty: not given
};

/// "probability" of a "bmin" element; every outlet over b.
struct ArchingProbability {
  std::string model;  ///< "logistic" | "probit" | "rate"
  double confidence = 0.9;
  bool fitted = false;     ///< false: every run arched or none did (only `note` is meaningful)
  bool separated = false;  ///< the interval is the gap between arching and flowing outlets
  double b50 = 0, low = 0, high = 0, b10 = 0, b90 = 0;
  bool open_low = false, open_high = false;  ///< the interval reached the end of the data
  double exposure = 0;                       ///< rate model: N* [grains]; 0 if not given
  std::string note;
  std::vector<std::pair<double, double>> curve;  ///< (b'/b, P(arch))
};

/// One "verdict_sensitivity" row: the case's runs judged with another hold and window.
struct VerdictSensitivityRow {
  double hold = 0, window = 0;  ///< [s]; 0: could not be read
  int undecided = 0;            ///< runs undecided at that window
  int observations = 0;         ///< runs fitted; 0: not given
  int arches = -1;              ///< runs judged arched; < 0: not given
  ArchingProbability curve;     ///< without `curve` points (the rows have none)
  std::string error;            ///< non-empty: the row is malformed (says where and why)
};

/// The new keys of one "bmin" element, checked.
struct ArchingCase {
  std::string name;
  double paper = -1;  ///< the paper's b_min/b; < 0: none
  std::optional<ArchingProbability> probability;
  std::optional<std::vector<ArchingOutcome>> outcomes;
  std::string verdict_rule;          ///< empty: not given
  int seeds_min = 0, seeds_max = 0;  ///< 0: not given
  double particle_steps = 0;         ///< 0: not given
  std::string error;  ///< non-empty: a key is malformed (says which); nothing else is set
                      ///< except the keys below, which are read on their own
  double max_time = 0, cap = 0;  ///< [s] "max_time", "cap"; 0: not given
  std::string timing_error;      ///< non-empty: "max_time" or "cap" is malformed
  bool has_sensitivity = false;  ///< "verdict_sensitivity" is given
  std::vector<VerdictSensitivityRow> sensitivity;
  std::string sensitivity_error;  ///< non-empty: "verdict_sensitivity" is not a list
};

/// Never throws for a malformed new key: it is described in `error`.
ArchingCase ReadArchingCase(const nlohmann::json& bmin_element, double paper_b_min_over_b);

/// Some case has a "probability" (a study with several seeds per outlet), or a malformed one.
bool AnyProbability(const std::vector<ArchingCase>& cases);

/// Table 2's header of the b50 column ("b50/b [90 % interval]" when every case has one
/// confidence).
std::string B50Header(const std::vector<ArchingCase>& cases);
/// "0.712 [0.690, 0.735]" (with "≤"/"≥" at an open end and " (gap)" for separated data), the
/// gist of the note when nothing was fitted, "-" without "probability". `header` from B50Header.
std::string B50Cell(const ArchingCase& c, const std::string& header);
std::string SpreadCell(const ArchingCase& c);  ///< "0.630–0.800" (b90/b–b10/b)
std::string SeedsCell(const ArchingCase& c);   ///< "4" or "4-8"
/// The DEM runs of the case: its outcomes when given, else `runs` (the "runs" array's size).
std::string DemRunsCell(const ArchingCase& c, std::size_t runs);

/// "k3: of 12 runs, 4 were undecided at 0.15 s; continued to 0.4 s, 3 of them arched and 1
/// flowed" (from "outcome_at_max_time" against "outcome"); empty when the outcomes do not say.
std::string CapSentence(const ArchingCase& c);

/// The paragraphs under Table 2: what could not be shown, the verdict rule (once if all cases
/// share it), how each b50 and its interval were found, what running on to the cap changed
/// (CapSentence). Nothing without any "probability".
void AddArchingNotes(HtmlReport& report, const std::vector<ArchingCase>& cases);
/// One figure per case with a fitted probability.
void AddArchingFigures(HtmlReport& report, const std::vector<ArchingCase>& cases);
/// "How b50 moves with the no-flow hold and the observation window": one row per
/// "verdict_sensitivity" row (the reduction's own rule, window = cap and the largest hold,
/// marked), then a note for each malformed row. Nothing when no case has the key.
void AddVerdictSensitivity(HtmlReport& report, const std::vector<ArchingCase>& cases);

}  // namespace silo::reports
