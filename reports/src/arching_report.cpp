#include "arching_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "silo/core/error.hpp"
#include "silo/reports/svg_plot.hpp"

namespace silo::reports {

namespace {

using json = nlohmann::json;

// A value as the message shows it: short, so that a long array does not bury the message.
std::string Shown(const json& v) {
  std::string text = v.dump();
  return text.size() > 60 ? text.substr(0, 57) + "..." : text;
}

const json& Member(const json& object, const char* key, const std::string& where) {
  if (!object.contains(key)) throw Error(fmt::format("{} has no \"{}\"", where, key));
  return object.at(key);
}

double NumberOf(const json& v, const std::string& what) {
  // nlohmann parses 1e400 to inf: a finite check as well as the type.
  if (!v.is_number() || !std::isfinite(v.get<double>()))
    throw Error(fmt::format("{} is {}, not a finite number", what, Shown(v)));
  return v.get<double>();
}

double PositiveOf(const json& v, const std::string& what) {
  const double x = NumberOf(v, what);
  if (x <= 0) throw Error(fmt::format("{} is {}, not positive", what, Shown(v)));
  return x;
}

bool BoolOf(const json& v, const std::string& what) {
  if (!v.is_boolean()) throw Error(fmt::format("{} is {}, not true or false", what, Shown(v)));
  return v.get<bool>();
}

std::string StringOf(const json& v, const std::string& what) {
  if (!v.is_string()) throw Error(fmt::format("{} is {}, not a string", what, Shown(v)));
  return v.get<std::string>();
}

// An optional flag: absent means false (older writers of the key set).
bool FlagOf(const json& object, const char* key, const std::string& where) {
  return object.contains(key) && BoolOf(object.at(key), fmt::format("{} \"{}\"", where, key));
}

// Two numbers [first, second] ("b50_interval", a point of "curve").
std::pair<double, double> PairOf(const json& v, const std::string& what, const char* form) {
  if (!v.is_array() || v.size() != 2)
    throw Error(fmt::format("{} is {}, not a pair of numbers {}", what, Shown(v), form));
  return {NumberOf(v[0], what + "[0]"), NumberOf(v[1], what + "[1]")};
}

// The fitted numbers, which only mean something when "fitted" is true, checked for the order the
// fit guarantees (b90 < b50 < b10, b50 inside its interval): a writer's slip shows here, not as a
// plot that contradicts its table.
// Without `with_curve` (a "verdict_sensitivity" row) there is no "curve" to read.
void ReadFittedNumbers(const json& p, const std::string& where, bool with_curve,
                       ArchingProbability& a) {
  auto key = [&](const char* k) { return fmt::format("{} \"{}\"", where, k); };
  a.b50 = PositiveOf(Member(p, "b50_over_b", where), key("b50_over_b"));
  std::tie(a.low, a.high) =
      PairOf(Member(p, "b50_interval", where), key("b50_interval"), "[low, high]");
  if (!(0 < a.low && a.low <= a.b50 && a.b50 <= a.high))
    throw Error(fmt::format("{} [{:g}, {:g}] does not hold b50_over_b = {:g}", key("b50_interval"),
                            a.low, a.high, a.b50));
  a.b10 = PositiveOf(Member(p, "b10_over_b", where), key("b10_over_b"));
  a.b90 = PositiveOf(Member(p, "b90_over_b", where), key("b90_over_b"));
  if (!(a.b90 <= a.b50 && a.b50 <= a.b10))
    throw Error(
        fmt::format("{}: b90_over_b = {:g}, b50_over_b = {:g}, b10_over_b = {:g} are not in the "
                    "order b90 <= b50 <= b10",
                    where, a.b90, a.b50, a.b10));
  if (p.contains("exposure")) a.exposure = NumberOf(p.at("exposure"), key("exposure"));
  if (!with_curve) return;
  const json& curve = Member(p, "curve", where);
  if (!curve.is_array() || curve.size() < 2)
    throw Error(fmt::format("{} is {}, not a list of at least two [b'/b, P(arch)] points",
                            key("curve"), Shown(curve)));
  for (std::size_t i = 0; i < curve.size(); ++i) {
    const auto point = PairOf(curve[i], fmt::format("{}[{}]", key("curve"), i), "[b'/b, P(arch)]");
    if (point.first <= 0 || point.second < 0 || point.second > 1)
      throw Error(fmt::format("{}[{}] = [{:g}, {:g}] is not a positive b'/b with P(arch) in [0, 1]",
                              key("curve"), i, point.first, point.second));
    a.curve.push_back(point);
  }
}

ArchingProbability ReadProbability(const json& p, const std::string& where,
                                   bool with_curve = true) {
  if (!p.is_object()) throw Error(fmt::format("{} is {}, not an object", where, Shown(p)));
  auto key = [&](const char* k) { return fmt::format("{} \"{}\"", where, k); };
  ArchingProbability a;
  a.model = StringOf(Member(p, "model", where), key("model"));
  if (a.model != "logistic" && a.model != "probit" && a.model != "rate")
    throw Error(fmt::format("{} is \"{}\", not logistic, probit or rate", key("model"), a.model));
  if (p.contains("confidence")) {
    a.confidence = NumberOf(p.at("confidence"), key("confidence"));
    if (a.confidence <= 0 || a.confidence >= 1)
      throw Error(fmt::format("{} is {:g}, not in (0, 1)", key("confidence"), a.confidence));
  }
  a.fitted = BoolOf(Member(p, "fitted", where), key("fitted"));
  a.note = StringOf(Member(p, "note", where), key("note"));
  if (!a.fitted) return a;  // b50 and the rest are 0: nothing more to read
  a.separated = FlagOf(p, "separated", where);
  a.open_low = FlagOf(p, "interval_open_low", where);
  a.open_high = FlagOf(p, "interval_open_high", where);
  ReadFittedNumbers(p, where, with_curve, a);
  return a;
}

std::vector<ArchingOutcome> ReadOutcomes(const json& list, const std::string& where) {
  if (!list.is_array()) throw Error(fmt::format("{} is {}, not a list", where, Shown(list)));
  std::vector<ArchingOutcome> outcomes;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string at = fmt::format("{}[{}]", where, i);
    const json& o = list[i];
    if (!o.is_object()) throw Error(fmt::format("{} is {}, not an object", at, Shown(o)));
    ArchingOutcome out;
    out.outlet_over_b =
        PositiveOf(Member(o, "outlet_over_b", at), fmt::format("{} \"outlet_over_b\"", at));
    out.outcome = StringOf(Member(o, "outcome", at), fmt::format("{} \"outcome\"", at));
    out.arched = BoolOf(Member(o, "arched", at), fmt::format("{} \"arched\"", at));
    if (out.outcome != "arched" && out.outcome != "flowed" && out.outcome != "undecided")
      throw Error(fmt::format("{} \"outcome\" is \"{}\", not arched, flowed or undecided", at,
                              out.outcome));
    // Only an undecided run takes its verdict from the rule; a decided one is its own verdict.
    if (out.outcome != "undecided" && out.arched != (out.outcome == "arched"))
      throw Error(fmt::format("{}: outcome \"{}\" but \"arched\" is {}", at, out.outcome,
                              out.arched ? "true" : "false"));
    if (o.contains("outcome_at_max_time")) {
      const std::string k = fmt::format("{} \"outcome_at_max_time\"", at);
      out.at_max_time = StringOf(o.at("outcome_at_max_time"), k);
      if (out.at_max_time != "arched" && out.at_max_time != "flowed" &&
          out.at_max_time != "undecided")
        throw Error(
            fmt::format("{} is \"{}\", not arched, flowed or undecided", k, out.at_max_time));
    }
    outcomes.push_back(out);
  }
  return outcomes;
}

int CountOf(const json& v, const std::string& what) {
  if (!v.is_number_integer() || v.get<long long>() < 0 || v.get<long long>() > 1'000'000'000)
    throw Error(fmt::format("{} is {}, not a whole number >= 0", what, Shown(v)));
  return v.get<int>();
}

// One "verdict_sensitivity" row; a malformed one keeps what was read before the fault (the hold
// and window, for its table row) and says why in `error`.
VerdictSensitivityRow ReadSensitivityRow(const json& r, const std::string& where) {
  VerdictSensitivityRow row;
  try {
    if (!r.is_object()) throw Error(fmt::format("{} is {}, not an object", where, Shown(r)));
    auto key = [&](const char* k) { return fmt::format("{} \"{}\"", where, k); };
    row.hold = PositiveOf(Member(r, "no_flow_hold", where), key("no_flow_hold"));
    row.window = PositiveOf(Member(r, "window", where), key("window"));
    if (!(row.window > row.hold))
      throw Error(fmt::format("{}: window {:g} s is not longer than the hold {:g} s", where,
                              row.window, row.hold));
    row.undecided = CountOf(Member(r, "undecided", where), key("undecided"));
    if (r.contains("observations")) {
      row.observations = CountOf(r.at("observations"), key("observations"));
      if (row.undecided > row.observations)
        throw Error(fmt::format("{}: {} runs undecided of {} observations", where, row.undecided,
                                row.observations));
    }
    if (r.contains("arches")) {
      row.arches = CountOf(r.at("arches"), key("arches"));
      if (r.contains("observations") && row.arches > row.observations)
        throw Error(
            fmt::format("{}: {} arches of {} observations", where, row.arches, row.observations));
    }
    row.curve = ReadProbability(r, where, false);
  } catch (const std::exception& e) {  // silo::Error from the checks; json's as a last guard
    row.error = e.what();
  }
  return row;
}

// "max_time", "cap" and "verdict_sensitivity": read apart from the other keys, so that a fault
// here spoils the sentence or the row it concerns and not the case's Table 2 cells.
void ReadReplayKeys(const json& bm, const std::string& where, ArchingCase& c) {
  // Each of the two on its own: a malformed max_time leaves the cap in the sentence.
  for (auto [key, value] : {std::pair<const char*, double*>{"max_time", &c.max_time},
                            std::pair<const char*, double*>{"cap", &c.cap}}) {
    if (!bm.contains(key)) continue;
    try {
      *value = PositiveOf(bm.at(key), fmt::format("{} \"{}\"", where, key));
    } catch (const std::exception& e) {
      c.timing_error += (c.timing_error.empty() ? "" : "; ") + std::string(e.what());
    }
  }
  if (c.max_time > 0 && c.cap > 0 && c.cap < c.max_time) {
    c.timing_error =
        fmt::format("{}: cap {:g} s is shorter than max_time {:g} s", where, c.cap, c.max_time);
    c.max_time = c.cap = 0;
  }
  if (!bm.contains("verdict_sensitivity")) return;
  c.has_sensitivity = true;
  const std::string at = where + " \"verdict_sensitivity\"";
  const json& list = bm.at("verdict_sensitivity");
  if (!list.is_array()) {
    c.sensitivity_error = fmt::format("{} is {}, not a list", at, Shown(list));
    return;
  }
  for (std::size_t i = 0; i < list.size(); ++i)
    c.sensitivity.push_back(ReadSensitivityRow(list[i], fmt::format("{}[{}]", at, i)));
}

void ReadSeeds(const json& s, const std::string& where, ArchingCase& c) {
  if (!s.is_object()) throw Error(fmt::format("{} is {}, not {{min, max}}", where, Shown(s)));
  for (const char* k : {"min", "max"})
    if (!Member(s, k, where).is_number_integer() || s.at(k).get<long long>() < 1)
      throw Error(
          fmt::format("{} \"{}\" is {}, not a whole number >= 1", where, k, Shown(s.at(k))));
  c.seeds_min = s.at("min").get<int>();
  c.seeds_max = s.at("max").get<int>();
  if (c.seeds_min > c.seeds_max)
    throw Error(fmt::format("{}: min {} > max {}", where, c.seeds_min, c.seeds_max));
}

// Three significant digits of `ref` (b/b lies between about 0.05 and 1) and the same decimals for
// the numbers beside it, so that a cell's numbers line up: 0.712 [0.690, 0.735], 0.0712 [0.0690,
// 0.0735].
int Decimals(double ref) {
  return ref > 0 ? std::clamp(2 - int(std::floor(std::log10(ref))), 0, 6) : 3;
}
std::string Fixed(double v, int decimals) { return fmt::format("{:.{}f}", v, decimals); }
std::string Percent(double fraction) { return fmt::format("{:g} %", 100 * fraction); }

// What the fit could not do, in a few words: from the outcomes when there are some (with the end
// of the tested outlets that bounds b50), else the note up to its first ':' or ';'.
std::string UnfittedGist(const ArchingCase& c) {
  if (c.outcomes && !c.outcomes->empty()) {
    const auto& o = *c.outcomes;
    const auto [lo, hi] = std::minmax_element(o.begin(), o.end(), [](const auto& a, const auto& b) {
      return a.outlet_over_b < b.outlet_over_b;
    });
    auto arched = [](const ArchingOutcome& x) { return x.arched; };
    if (std::all_of(o.begin(), o.end(), arched))
      return fmt::format("every run arched: b50/b above {}",
                         Fixed(hi->outlet_over_b, Decimals(hi->outlet_over_b)));
    if (std::none_of(o.begin(), o.end(), arched))
      return fmt::format("no run arched: b50/b below {}",
                         Fixed(lo->outlet_over_b, Decimals(lo->outlet_over_b)));
  }
  const std::string& note = c.probability->note;
  const std::string gist = note.substr(0, note.find_first_of(":;"));
  return gist.empty() ? "not fitted" : "not fitted: " + gist;
}

// A sensitivity row's unfitted fit in a few words: from its counts, else from its note.
std::string UnfittedRowGist(const VerdictSensitivityRow& r) {
  if (r.arches == 0) return "no run arched";
  if (r.arches > 0 && r.observations > 0 && r.arches == r.observations) return "every run arched";
  const std::string& note = r.curve.note;
  const std::string gist = note.substr(0, note.find_first_of(":;"));
  return gist.empty() ? "not fitted" : "not fitted: " + gist;
}

// "0.712 [0.690, 0.735]" of a fitted probability (its confidence added when `header` names
// none).
std::string FittedB50Text(const ArchingProbability& p, const std::string& header) {
  const int d = Decimals(p.b50);
  std::string cell = fmt::format("{} [{}{}, {}{}]", Fixed(p.b50, d), p.open_low ? "≤" : "",
                                 Fixed(p.low, d), p.open_high ? "≥" : "", Fixed(p.high, d));
  if (p.separated) cell += " (gap)";
  if (header.find('%') == std::string::npos) cell += " (" + Percent(p.confidence) + ")";
  return cell;
}

std::string SpreadText(const ArchingProbability& p) {
  const int d = Decimals(p.b50);
  return Fixed(p.b90, d) + "–" + Fixed(p.b10, d);
}

// A time as the report writes it: "0.15 s".
std::string Seconds(double t) { return fmt::format("{:.3g} s", t); }

bool Same(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), 1.0); }

// The confidence every case with a probability shares, if they share one.
std::optional<double> SharedConfidence(const std::vector<ArchingCase>& cases) {
  std::optional<double> shared;
  for (const ArchingCase& c : cases) {
    if (!c.probability) continue;
    if (shared && *shared != c.probability->confidence) return std::nullopt;
    shared = c.probability->confidence;
  }
  return shared;
}

// The outcomes' seeds per outlet when "seeds_per_outlet" is not given: runs per distinct outlet.
std::pair<int, int> SeedsFromOutcomes(const std::vector<ArchingOutcome>& outcomes) {
  std::map<double, int> per_outlet;
  for (const ArchingOutcome& o : outcomes) ++per_outlet[o.outlet_over_b];
  int lo = 0, hi = 0;
  for (const auto& [outlet, n] : per_outlet) {
    lo = lo == 0 ? n : std::min(lo, n);
    hi = std::max(hi, n);
  }
  return {lo, hi};
}

// `text` ending in one full stop, whether or not the writer gave it one.
std::string Sentence(const std::string& text) {
  return !text.empty() && text.back() == '.' ? text : text + ".";
}

std::string ModelWords(const ArchingProbability& p) {
  if (p.model != "rate") return p.model;
  return p.exposure > 0 ? fmt::format("rate model, b50 stated for N* = {:.3g} grains", p.exposure)
                        : "rate model";
}

// A deterministic vertical offset in [-0.03, 0.03] for outcome i (the golden-ratio sequence: no
// two of the first hundreds coincide, no random numbers), so that seeds with one verdict at one
// outlet do not hide each other.
double Jitter(std::size_t i) {
  const double f = std::fmod(0.5 + 0.6180339887498949 * double(i), 1.0);
  return 0.06 * f - 0.03;
}

// An 'x' drawn as one polyline through its centre: the plot helpers have one point type, and an
// undecided run must look different from a decided one.
Series Cross(double x, double y, double dx, double dy, const std::string& color) {
  return Series{"",
                {x - dx, x + dx, x, x - dx, x + dx},
                {y - dy, y + dy, y, y + dy, y - dy},
                SeriesStyle::kLines,
                color,
                false};
}

constexpr const char* kArchedColor = "#d62728";
constexpr const char* kFlowedColor = "#1f77b4";
constexpr const char* kUndecidedColor = "#ff7f0e";
constexpr const char* kCurveColor = "#333333";
constexpr const char* kIntervalColor = "#9467bd";
constexpr const char* kPaperColor = "#2ca02c";

// The tested range of b'/b: the curve's and the outcomes'.
std::pair<double, double> TestedRange(const ArchingCase& c) {
  double lo = c.probability->curve.front().first, hi = lo;
  for (const auto& [x, p] : c.probability->curve) lo = std::min(lo, x), hi = std::max(hi, x);
  if (c.outcomes)
    for (const ArchingOutcome& o : *c.outcomes)
      lo = std::min(lo, o.outlet_over_b), hi = std::max(hi, o.outlet_over_b);
  return {lo, hi};
}

// The paper's b_min/b is drawn when it lies near the tested outlets: far off (k1's 0.075 against
// outlets around 0.5) it would squeeze the data into a corner; the caption says so instead.
bool PaperDrawn(const ArchingCase& c) {
  const auto [lo, hi] = TestedRange(c);
  return c.paper > 0 && c.paper >= lo - (hi - lo) && c.paper <= hi + (hi - lo);
}

void AddOutcomeSeries(Plot& plot, const ArchingCase& c) {
  if (!c.outcomes) return;
  const auto [lo, hi] = TestedRange(c);
  const double dx = 0.008 * std::max(hi - lo, 0.05 * hi), dy = 0.025;
  Series arched{"arched", {}, {}, SeriesStyle::kPoints, kArchedColor, false};
  Series flowed{"flowed", {}, {}, SeriesStyle::kPoints, kFlowedColor, false};
  Series undecided{"undecided at the cap (placed by the rule)",
                   {},
                   {},
                   SeriesStyle::kPoints,
                   kUndecidedColor,
                   false};
  std::vector<Series> crosses;
  for (std::size_t i = 0; i < c.outcomes->size(); ++i) {
    const ArchingOutcome& o = (*c.outcomes)[i];
    const double y = (o.arched ? 1.0 : 0.0) + Jitter(i);
    Series& s = o.outcome == "undecided" ? undecided : o.arched ? arched : flowed;
    s.x.push_back(o.outlet_over_b);
    s.y.push_back(y);
    if (o.outcome == "undecided") crosses.push_back(Cross(o.outlet_over_b, y, dx, dy, s.color));
  }
  for (Series* s : {&arched, &flowed, &undecided})
    if (!s->x.empty()) plot.series.push_back(*s);
  plot.series.insert(plot.series.end(), crosses.begin(), crosses.end());
}

Plot ProbabilityPlot(const ArchingCase& c) {
  const ArchingProbability& p = *c.probability;
  Plot plot{"P(arch | b'): " + c.name, "b'/b [-]", "P(arch) [-]", {}, std::nullopt};
  Series curve{"fitted " + p.model + " curve", {}, {}, SeriesStyle::kLines, kCurveColor, false};
  for (const auto& [x, y] : p.curve) {
    curve.x.push_back(x);
    curve.y.push_back(y);
  }
  plot.series.push_back(curve);
  AddOutcomeSeries(plot, c);
  // The interval as a bracket over the points: its two ends and a bar just above P = 1.
  const int d = Decimals(p.b50);
  plot.series.push_back(
      Series{fmt::format("{} interval of b50/b [{}, {}]{}", Percent(p.confidence), Fixed(p.low, d),
                         Fixed(p.high, d), p.separated ? " (gap)" : ""),
             {p.low, p.low, p.high, p.high},
             {-0.06, 1.06, 1.06, -0.06},
             SeriesStyle::kLines,
             kIntervalColor,
             true});
  plot.series.push_back(Series{fmt::format("b50/b = {}", Fixed(p.b50, d)),
                               {p.b50},
                               {0.5},
                               SeriesStyle::kPoints,
                               kIntervalColor,
                               false});
  if (PaperDrawn(c))
    plot.series.push_back(Series{fmt::format("paper b_min/b = {:.3g}", c.paper),
                                 {c.paper, c.paper},
                                 {-0.06, 1.06},
                                 SeriesStyle::kLinesPoints,
                                 kPaperColor,
                                 false});
  return plot;
}

std::string FigureCaption(const ArchingCase& c) {
  const ArchingProbability& p = *c.probability;
  std::string caption = fmt::format(
      "Probability that case {}'s outlet arches against b'/b: each run at 1 (arched) or 0 "
      "(flowed) by its verdict, spread vertically by up to 0.03 so that seeds with one verdict at "
      "one outlet stay apart; runs still undecided at the cap are marked with a cross and placed "
      "by the verdict rule. Line: P(arch) of the {} model fitted by maximum likelihood{}; dashed "
      "bracket: the {} interval of b50/b{}.",
      c.name, p.model,
      p.model == "rate" && p.exposure > 0
          ? fmt::format(" (an arch within N* = {:.3g} grains)", p.exposure)
          : "",
      Percent(p.confidence),
      p.separated ? ", from the gap between the arching and the flowing outlets" : "");
  if (PaperDrawn(c))
    caption += fmt::format(" Green: the paper's b_min/b = {:.3g}.", c.paper);
  else if (c.paper > 0)
    caption += fmt::format(
        " The paper's b_min/b = {:.3g} lies far outside the tested outlets and is not drawn.",
        c.paper);
  return caption;
}

}  // namespace

ArchingCase ReadArchingCase(const json& bm, double paper_b_min_over_b) {
  ArchingCase c;
  c.name = bm.value("name", "?");
  c.paper = paper_b_min_over_b;
  const std::string where = fmt::format("study.json bmin '{}'", c.name);
  ReadReplayKeys(bm, where, c);
  try {
    if (bm.contains("probability"))
      c.probability = ReadProbability(bm.at("probability"), where + " \"probability\"");
    if (bm.contains("outcomes"))
      c.outcomes = ReadOutcomes(bm.at("outcomes"), where + " \"outcomes\"");
    if (bm.contains("verdict_rule"))
      c.verdict_rule = StringOf(bm.at("verdict_rule"), where + " \"verdict_rule\"");
    if (bm.contains("seeds_per_outlet"))
      ReadSeeds(bm.at("seeds_per_outlet"), where + " \"seeds_per_outlet\"", c);
    if (bm.contains("particle_steps"))
      c.particle_steps = NumberOf(bm.at("particle_steps"), where + " \"particle_steps\"");
  } catch (const std::exception& e) {  // silo::Error from the checks; json's as a last guard
    ArchingCase bad;
    bad.name = c.name;
    bad.paper = c.paper;
    bad.error = e.what();
    bad.max_time = c.max_time;
    bad.cap = c.cap;
    bad.timing_error = c.timing_error;
    bad.has_sensitivity = c.has_sensitivity;
    bad.sensitivity = c.sensitivity;
    bad.sensitivity_error = c.sensitivity_error;
    return bad;
  }
  return c;
}

bool AnyProbability(const std::vector<ArchingCase>& cases) {
  return std::any_of(cases.begin(), cases.end(), [](const ArchingCase& c) {
    return c.probability.has_value() || !c.error.empty();
  });
}

std::string B50Header(const std::vector<ArchingCase>& cases) {
  const std::optional<double> shared = SharedConfidence(cases);
  return shared ? fmt::format("b50/b [{} interval]", Percent(*shared)) : "b50/b [interval]";
}

std::string B50Cell(const ArchingCase& c, const std::string& header) {
  if (!c.error.empty()) return "could not be shown (see below)";
  if (!c.probability) return "-";
  const ArchingProbability& p = *c.probability;
  if (!p.fitted) return UnfittedGist(c);
  // Cases with different confidences: the header names none, so each cell names its own.
  return FittedB50Text(p, header);
}

std::string SpreadCell(const ArchingCase& c) {
  if (!c.probability || !c.probability->fitted) return "-";
  return SpreadText(*c.probability);
}

std::string SeedsCell(const ArchingCase& c) {
  auto [lo, hi] = std::pair<int, int>{c.seeds_min, c.seeds_max};
  if (lo == 0 && c.outcomes) std::tie(lo, hi) = SeedsFromOutcomes(*c.outcomes);
  if (lo == 0) return "-";
  return lo == hi ? std::to_string(lo) : fmt::format("{}-{}", lo, hi);
}

std::string DemRunsCell(const ArchingCase& c, std::size_t runs) {
  return std::to_string(c.outcomes ? c.outcomes->size() : runs);
}

std::string CapSentence(const ArchingCase& c) {
  if (!c.outcomes || c.outcomes->empty()) return "";
  const auto& o = *c.outcomes;
  if (std::any_of(o.begin(), o.end(), [](const auto& x) { return x.at_max_time.empty(); }))
    return "";  // older study.json: not said for every run
  // Runs made only to max_time (no cap beyond it): there was nothing to continue.
  if (c.max_time > 0 && c.cap > 0 && !(c.cap > c.max_time)) return "";
  const std::string max_time = c.max_time > 0 ? Seconds(c.max_time) : "max_time";
  const std::string cap = c.cap > 0 ? Seconds(c.cap) : "the cap";
  int undecided = 0, arched = 0, flowed = 0, still = 0, changed = 0;
  for (const ArchingOutcome& x : o) {
    if (x.at_max_time != "undecided") {
      changed += x.outcome != x.at_max_time;
      continue;
    }
    ++undecided;
    arched += x.outcome == "arched";
    flowed += x.outcome == "flowed";
    still += x.outcome == "undecided";
  }
  std::string text = fmt::format("{}: of {} runs, ", c.name, o.size());
  if (undecided == 0) {
    text += fmt::format("none was undecided at {}", max_time);
  } else {
    text += fmt::format("{} {} undecided at {}; continued to {}, ", undecided,
                        undecided == 1 ? "was" : "were", max_time, cap);
    struct Part {
      int n;
      const char* one;   // the verb for one run
      const char* many;  // and for several
    };
    std::vector<Part> parts;
    for (const Part& p : {Part{arched, "arched", "arched"}, Part{flowed, "flowed", "flowed"},
                          Part{still, "was still undecided (placed by the verdict rule)",
                               "were still undecided (placed by the verdict rule)"}})
      if (p.n > 0) parts.push_back(p);
    for (std::size_t i = 0; i < parts.size(); ++i) {
      const Part& p = parts[i];
      if (i > 0) text += i + 1 == parts.size() ? " and " : ", ";
      if (undecided == 1)
        text += std::string("it ") + p.one;
      else if (parts.size() == 1)
        text += fmt::format("all {} {}", p.n, p.many);
      else
        text += fmt::format("{}{} {}", p.n, i == 0 ? " of them" : "", p.n == 1 ? p.one : p.many);
    }
  }
  if (changed > 0)
    text += fmt::format("; {} {} decided at {} ended otherwise at {}", changed,
                        changed == 1 ? "run" : "runs", max_time, cap);
  return text;
}

void AddArchingNotes(HtmlReport& report, const std::vector<ArchingCase>& cases) {
  if (!AnyProbability(cases)) return;
  for (const ArchingCase& c : cases)
    if (!c.error.empty())
      report.AddNote(fmt::format("The arching probability of case {} could not be shown: {}.",
                                 c.name, c.error));
  for (const ArchingCase& c : cases)
    if (!c.timing_error.empty())
      report.AddNote(
          fmt::format("The run length of case {} could not be shown: {}.", c.name, c.timing_error));
  std::vector<const ArchingCase*> ruled;
  for (const ArchingCase& c : cases)
    if (!c.verdict_rule.empty()) ruled.push_back(&c);
  const bool one_rule = std::all_of(ruled.begin(), ruled.end(), [&](const ArchingCase* c) {
    return c->verdict_rule == ruled.front()->verdict_rule;
  });
  if (!ruled.empty() && one_rule) {
    report.AddParagraph("How each run was judged: " + Sentence(ruled.front()->verdict_rule));
  } else if (!ruled.empty()) {
    std::string rules;
    for (const ArchingCase* c : ruled)
      rules += fmt::format("{}: {} ", c->name, Sentence(c->verdict_rule));
    report.AddParagraph("How each run was judged: " + rules);
  }
  std::string notes;
  for (const ArchingCase& c : cases) {
    if (!c.probability) continue;
    const ArchingProbability& p = *c.probability;
    std::string what = p.fitted
                           ? fmt::format("{}, {} interval", ModelWords(p), Percent(p.confidence))
                           : ModelWords(p) + ", not fitted";
    if (c.outcomes) what += fmt::format("; {} runs", c.outcomes->size());
    if (c.particle_steps > 0) what += fmt::format(", {:.3g} particle-steps", c.particle_steps);
    notes += fmt::format("{} ({}): {} ", c.name, what, Sentence(p.note));
  }
  if (!notes.empty())
    report.AddParagraph(
        "How each b50/b and its interval were found (b50: the outlet at which half the fills "
        "arch; ≤ or ≥ mark an interval that reached the smallest or largest outlet tested, so "
        "that end is open; (gap): every seed agreed at every outlet, and the interval comes from "
        "the gap between the arching and the flowing outlets): " +
        notes);
  std::string continued;
  for (const ArchingCase& c : cases)
    if (const std::string sentence = CapSentence(c); !sentence.empty())
      continued += sentence + ". ";
  if (!continued.empty())
    report.AddParagraph(
        "What running on from max_time to the cap changed (runs still undecided at max_time "
        "were continued; the verdicts above are those at the cap): " +
        continued);
}

void AddArchingFigures(HtmlReport& report, const std::vector<ArchingCase>& cases) {
  int figure = 0;
  for (const ArchingCase& c : cases) {
    if (!c.probability || !c.probability->fitted) continue;
    report.AddFigure(RenderSvg(ProbabilityPlot(c), fmt::format("sarch{}", figure++)),
                     FigureCaption(c), "study.json (bmin: probability, outcomes)");
  }
}

namespace {

// The b50 column's header of the sensitivity table: one confidence for every fitted row, or none.
std::string SensitivityB50Header(const std::vector<ArchingCase>& cases) {
  std::optional<double> shared;
  for (const ArchingCase& c : cases)
    for (const VerdictSensitivityRow& r : c.sensitivity) {
      if (!r.error.empty() || !r.curve.fitted) continue;
      if (shared && *shared != r.curve.confidence) return "b50/b [interval]";
      shared = r.curve.confidence;
    }
  return shared ? fmt::format("b50/b [{} interval]", Percent(*shared)) : "b50/b [interval]";
}

// The row judged as the reduction judged its runs: window = the cap (else the longest window of
// the case's rows) and the longest hold among the rows at that window; nullptr if none is.
const VerdictSensitivityRow* RuleRow(const ArchingCase& c) {
  double window = c.cap;
  if (!(window > 0))
    for (const VerdictSensitivityRow& r : c.sensitivity)
      if (r.error.empty()) window = std::max(window, r.window);
  const VerdictSensitivityRow* rule = nullptr;
  for (const VerdictSensitivityRow& r : c.sensitivity)
    if (r.error.empty() && Same(r.window, window) && (!rule || r.hold > rule->hold)) rule = &r;
  if (!rule) return nullptr;
  // The largest hold of all the rows: a longer one at another window means the cap's rows lack it.
  for (const VerdictSensitivityRow& r : c.sensitivity)
    if (r.error.empty() && r.hold > rule->hold && !Same(r.hold, rule->hold)) return nullptr;
  return rule;
}

}  // namespace

void AddVerdictSensitivity(HtmlReport& report, const std::vector<ArchingCase>& cases) {
  if (std::none_of(cases.begin(), cases.end(),
                   [](const ArchingCase& c) { return c.has_sensitivity; }))
    return;
  const std::string header = SensitivityB50Header(cases);
  Table t{
      "How b50 moves with the no-flow hold and the observation window: each case's runs "
      "judged again with other no-flow holds (how long the outlet velocity must stay below "
      "the no-flow velocity for an arch) and observation windows (a run is made up to the "
      "cap; a verdict at a shorter window or hold is replayed from its time series), and "
      "P(arch | b') fitted again to those verdicts. Runs undecided at a window are placed by "
      "the undecided rule. The row marked (the reduction's rule) is judged as Table 2's b50 "
      "(window = the cap, the longest hold). A b50 that stays put across the rows does not "
      "depend on the observation window.",
      "study.json (bmin: verdict_sensitivity, cap)",
      {"case", "hold [s]", "window [s]", "runs undecided at that window", header, "b90-b10"},
      {}};
  std::vector<std::string> problems;
  for (const ArchingCase& c : cases) {
    if (!c.sensitivity_error.empty())
      problems.push_back(fmt::format("The verdict sensitivity of case {} could not be shown: {}.",
                                     c.name, c.sensitivity_error));
    const VerdictSensitivityRow* rule = RuleRow(c);
    for (std::size_t i = 0; i < c.sensitivity.size(); ++i) {
      const VerdictSensitivityRow& r = c.sensitivity[i];
      const std::string hold = r.hold > 0 ? fmt::format("{:.3g}", r.hold) : "-";
      const std::string window = r.window > 0 ? fmt::format("{:.3g}", r.window) : "-";
      if (!r.error.empty()) {
        t.rows.push_back({c.name, hold, window, "-", "could not be shown (see below)", "-"});
        problems.push_back(fmt::format(
            "Row {} of case {}'s verdict sensitivity could not be shown: {}.", i, c.name, r.error));
        continue;
      }
      const std::string undecided = r.observations > 0
                                        ? fmt::format("{} of {}", r.undecided, r.observations)
                                        : std::to_string(r.undecided);
      t.rows.push_back({&r == rule ? c.name + " (the reduction's rule)" : c.name, hold, window,
                        undecided,
                        r.curve.fitted ? FittedB50Text(r.curve, header) : UnfittedRowGist(r),
                        r.curve.fitted ? SpreadText(r.curve) : "-"});
    }
  }
  if (!t.rows.empty()) report.AddTable(t);
  for (const std::string& p : problems) report.AddNote(p);
}

}  // namespace silo::reports
