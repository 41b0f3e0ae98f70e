#include "silo/studies/shear_speed_vs_error.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>

#include "silo/core/error.hpp"

namespace silo::studies {

namespace {

using json = nlohmann::json;
constexpr double kDeg = 180.0 / 3.14159265358979323846;

// One quantity read from a test; nullopt where the test has none (the chain refused the points,
// or gave no such number).
struct Quantity {
  std::string name, unit;
  std::function<std::optional<double>(const ShearTestCaseResult&)> read;
};

std::vector<Quantity> QuantitiesOf(const std::vector<double>& levels) {
  std::vector<Quantity> q;
  for (std::size_t i = 0; i < levels.size(); ++i)
    q.push_back({fmt::format("sigma_c at {:g} Pa", levels[i]), "Pa",
                 [i](const ShearTestCaseResult& r) -> std::optional<double> {
                   if (i >= r.levels.size() || !r.levels[i].evaluated) return std::nullopt;
                   return r.levels[i].sigma_c;
                 }});
  const auto scaled = [](const std::optional<double>& v, double f) -> std::optional<double> {
    return v ? std::optional<double>(*v * f) : std::nullopt;
  };
  q.push_back(
      {"phi_e", "deg", [=](const ShearTestCaseResult& r) { return scaled(r.phi_e, kDeg); }});
  q.push_back(
      {"phi_x", "deg", [=](const ShearTestCaseResult& r) { return scaled(r.phi_x, kDeg); }});
  q.push_back({"ff", "-", [](const ShearTestCaseResult& r) { return r.flow_factor; }});
  q.push_back({"b_min_over_b", "-", [=](const ShearTestCaseResult& r) {
                 return scaled(r.b_min, 1.0 / r.outlet_diameter);
               }});
  return q;
}

struct Sample {
  std::size_t n = 0;
  double mean = 0, sd = 0;
};

Sample SampleOf(const std::vector<double>& v) {
  Sample s;
  s.n = v.size();
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  if (v.size() < 2) return s;
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.sd = std::sqrt(ss / static_cast<double>(v.size() - 1));
  return s;
}

std::vector<const ShearTestCaseResult*> TestsOf(const std::vector<ShearTestCaseResult>& results,
                                                const std::string& case_name,
                                                const std::string& setting) {
  std::vector<const ShearTestCaseResult*> out;
  for (const ShearTestCaseResult& r : results)
    if (r.name == case_name && r.setting == setting) out.push_back(&r);
  return out;
}

ShearQuantityError Compare(const Quantity& q, const std::vector<const ShearTestCaseResult*>& tests,
                           const std::vector<const ShearTestCaseResult*>& reference) {
  const auto values = [&](const std::vector<const ShearTestCaseResult*>& set) {
    std::vector<double> v;
    for (const ShearTestCaseResult* r : set)
      if (const auto x = q.read(*r)) v.push_back(*x);
    return v;
  };
  const Sample s = SampleOf(values(tests)), ref = SampleOf(values(reference));
  ShearQuantityError e;
  e.name = q.name;
  e.unit = q.unit;
  e.n = s.n;
  e.reference_n = ref.n;
  e.mean = s.mean;
  e.sd = s.sd;
  e.reference_mean = ref.mean;
  e.reference_sd = ref.sd;
  e.difference = s.mean - ref.mean;
  e.scatter = std::sqrt(0.5 * (s.sd * s.sd + ref.sd * ref.sd));
  if (s.n == 0 && ref.n == 0)
    e.within = true;  // neither setting has the number (e.g. no critical point): they agree
  else if (s.n < 2 || ref.n < 2)
    e.within = false;  // no scatter to compare with, or only one side has the number
  else
    e.within = std::abs(e.difference) <= e.scatter;
  return e;
}

json JsonOr(double v, bool has) { return has ? json(v) : json(nullptr); }

}  // namespace

ShearSpeedVsError CompareShearSettings(const std::vector<ShearTestCaseResult>& results,
                                       const std::vector<ShearTestSetting>& settings,
                                       const std::string& reference,
                                       const std::vector<double>& levels) {
  ShearSpeedVsError table;
  table.reference = reference;
  const std::vector<Quantity> quantities = QuantitiesOf(levels);
  std::vector<std::string> cases;
  for (const ShearTestCaseResult& r : results)
    if (std::find(cases.begin(), cases.end(), r.name) == cases.end()) cases.push_back(r.name);
  for (const std::string& c : cases) {
    const auto ref_tests = TestsOf(results, c, reference);
    if (ref_tests.empty())
      throw Error(
          fmt::format("shear speed vs error: case '{}' has no test at the reference "
                      "setting '{}'",
                      c, reference));
    for (const ShearTestSetting& setting : settings) {
      const auto tests = TestsOf(results, c, setting.name);
      if (tests.empty()) continue;
      ShearSpeedVsErrorRow row;
      row.case_name = c;
      row.setting = setting.name;
      row.inertial_number = setting.inertial_number;
      row.width_diameters = setting.width_diameters;
      row.seeds = tests.size();
      for (const ShearTestCaseResult* r : tests) {
        row.particle_steps += r->particle_steps / static_cast<double>(tests.size());
        row.wall_seconds += r->wall_seconds / static_cast<double>(tests.size());
      }
      row.comparable = true;
      for (const Quantity& q : quantities) {
        row.quantities.push_back(Compare(q, tests, ref_tests));
        if (setting.name == reference)
          row.quantities.back().within = true;  // the yardstick itself, even with one value
        row.comparable = row.comparable && row.quantities.back().within;
      }
      table.rows.push_back(row);
    }
  }
  // The cheapest setting comparable for every case: its cost is the mean over its rows.
  double best_cost = 0, reference_cost = 0;
  for (const ShearTestSetting& setting : settings) {
    double cost = 0;
    int n = 0;
    bool all = true;
    for (const ShearSpeedVsErrorRow& row : table.rows)
      if (row.setting == setting.name) {
        cost += row.particle_steps;
        ++n;
        all = all && row.comparable;
      }
    if (n == 0) continue;
    cost /= n;
    if (setting.name == reference) reference_cost = cost;
    if (all && (table.recommended.empty() || cost < best_cost)) {
      table.recommended = setting.name;
      best_cost = cost;
    }
  }
  table.recommendation =
      table.recommended == reference
          ? fmt::format(
                "no setting cheaper than the reference {} is within its seed scatter for "
                "every case and quantity: the reference stays",
                reference)
      : table.recommended.empty()
          ? "no setting is within the seed scatter for every case"
          : fmt::format(
                "{}: the cheapest setting within the seed scatter of the reference {} for "
                "every case and quantity ({:.3g} against {:.3g} particle-steps per test, "
                "{:.2f}x cheaper)",
                table.recommended, reference, best_cost, reference_cost,
                best_cost > 0 ? reference_cost / best_cost : 0.0);
  return table;
}

std::string ShearSpeedVsErrorJson(const ShearSpeedVsError& table) {
  json rows = json::array();
  for (const ShearSpeedVsErrorRow& row : table.rows) {
    json quantities = json::array();
    for (const ShearQuantityError& q : row.quantities)
      quantities.push_back({{"name", q.name},
                            {"unit", q.unit},
                            {"n", q.n},
                            {"mean", JsonOr(q.mean, q.n > 0)},
                            {"sd", JsonOr(q.sd, q.n > 1)},
                            {"reference_n", q.reference_n},
                            {"reference_mean", JsonOr(q.reference_mean, q.reference_n > 0)},
                            {"reference_sd", JsonOr(q.reference_sd, q.reference_n > 1)},
                            {"difference", JsonOr(q.difference, q.n > 0 && q.reference_n > 0)},
                            {"scatter", JsonOr(q.scatter, q.n > 1 && q.reference_n > 1)},
                            {"within_seed_scatter", q.within}});
    rows.push_back({{"case", row.case_name},
                    {"setting", row.setting},
                    {"inertial_number", row.inertial_number},
                    {"cell_width_diameters", row.width_diameters},
                    {"seeds", row.seeds},
                    {"particle_steps", row.particle_steps},
                    {"wall_seconds", row.wall_seconds},
                    {"quantities", quantities},
                    {"comparable", row.comparable}});
  }
  const json j = {{"reference", table.reference},
                  {"rule",
                   "within the seed scatter: |mean - reference mean| <= sqrt((sd^2 + sd_ref^2)/2), "
                   "the pooled single-seed standard deviation; comparable: every quantity within"},
                  {"rows", rows},
                  {"recommended", table.recommended},
                  {"recommendation", table.recommendation}};
  return j.dump();
}

}  // namespace silo::studies
