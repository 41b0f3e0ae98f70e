#include "silo/tomas/shear_test.hpp"

#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <map>

#include "silo/core/csv.hpp"
#include "silo/core/input_table.hpp"

namespace silo::tomas::jenike {
namespace {

std::string Num(double v) { return fmt::format("{:g}", v); }

[[noreturn]] void FailAt(const InputLocation& where, const std::string& key,
                         const std::string& value, const std::string& rule) {
  throw InputError(where, key, value, rule);
}

using WhereOf = std::function<InputLocation(const std::string& local_key)>;

void ValidateLevel(const ConsolidationLevel& level, const std::string& prefix,
                   const WhereOf& where_of) {
  if (level.shear.size() < 2)
    FailAt(where_of("shear_sigma"), prefix + "shear",
           std::to_string(level.shear.size()) + " point(s)",
           "a yield locus needs at least 2 shear-to-failure points");
  for (std::size_t i = 0; i < level.shear.size(); ++i) {
    const auto& p = level.shear[i];
    const std::string at = prefix + "shear[" + std::to_string(i) + "]";
    if (!std::isfinite(p.sigma) || p.sigma < 0)
      FailAt(where_of("shear_sigma"), at + ".sigma", Num(p.sigma), "normal stress must be >= 0");
    if (!std::isfinite(p.tau) || p.tau <= 0)
      FailAt(where_of("shear_tau"), at + ".tau", Num(p.tau), "shear stress must be > 0");
    if (i > 0 && !(p.sigma > level.shear[i - 1].sigma))
      FailAt(where_of("shear_sigma"), at + ".sigma", Num(p.sigma),
             "shear normal stresses must increase strictly (previous " +
                 Num(level.shear[i - 1].sigma) + ")");
  }
  const auto& pre = level.pre_shear;
  if (!std::isfinite(pre.sigma) || pre.sigma <= 0)
    FailAt(where_of("pre_shear_sigma"), prefix + "pre_shear_sigma", Num(pre.sigma), "must be > 0");
  if (!std::isfinite(pre.tau) || pre.tau <= 0)
    FailAt(where_of("pre_shear_tau"), prefix + "pre_shear_tau", Num(pre.tau), "must be > 0");
  if (!(pre.sigma > level.shear.back().sigma))
    FailAt(where_of("pre_shear_sigma"), prefix + "pre_shear_sigma", Num(pre.sigma),
           "the pre-shear normal stress must exceed every shear point's (largest " +
               Num(level.shear.back().sigma) + ")");
  if (level.bulk_density && !(*level.bulk_density > 0 && std::isfinite(*level.bulk_density)))
    FailAt(where_of("bulk_density"), prefix + "bulk_density", Num(*level.bulk_density),
           "must be > 0 [kg/m^3]");
}

void ValidateWall(const ShearTest& test) {
  for (std::size_t i = 0; i < test.wall.size(); ++i) {
    const auto& p = test.wall[i];
    const std::string at = "wall[" + std::to_string(i) + "]";
    if (!std::isfinite(p.sigma) || p.sigma <= 0)
      FailAt(test.where, at + ".sigma", Num(p.sigma), "wall normal stress must be > 0");
    if (!std::isfinite(p.tau) || p.tau < 0)
      FailAt(test.where, at + ".tau", Num(p.tau), "wall shear stress must be >= 0");
    if (p.tau >= p.sigma * std::tan(1.5533))  // 89 deg
      FailAt(test.where, at + ".tau", Num(p.tau), "wall friction angle must be below 89 deg");
  }
}

std::vector<StressPoint> Zip(const InputTable& t, const std::string& sigma_key,
                             const std::string& tau_key, double unit) {
  const auto sigma = t.GetDoubleArray(sigma_key);
  const auto tau = t.GetDoubleArray(tau_key);
  if (sigma.size() != tau.size())
    t.Fail(tau_key, fmt::format("must have as many entries as {} ({} vs {})", sigma_key, tau.size(),
                                sigma.size()));
  std::vector<StressPoint> points;
  for (std::size_t i = 0; i < sigma.size(); ++i) points.push_back({sigma[i] * unit, tau[i] * unit});
  return points;
}

ShearTest FromToml(const InputTable& root) {
  ShearTest test;
  test.where = root.Where();
  test.name = root.GetString("name", "");
  if (!root.Has("stress_unit"))
    throw InputError(root.Where(), "stress_unit", "",
                     "is required: \"Pa\" or \"kPa\" (units are never guessed)");
  const double unit = StressUnitToPascal(root.RequireString("stress_unit"),
                                         root.Where("stress_unit"), "stress_unit");
  const auto levels = root.TableArray("level");
  if (levels.empty())
    throw InputError(root.Where(), "level", "", "at least one [[level]] table is required");
  for (std::size_t i = 0; i < levels.size(); ++i) {
    const auto& t = levels[i];
    ConsolidationLevel level;
    level.where = t.Where();
    level.pre_shear = {t.RequireDouble("pre_shear_sigma") * unit,
                       t.RequireDouble("pre_shear_tau") * unit};
    level.shear = Zip(t, "shear_sigma", "shear_tau", unit);
    level.bulk_density = t.OptionalDouble("bulk_density");
    ValidateLevel(level, "level[" + std::to_string(i) + "].",
                  [&t](const std::string& key) { return t.Where(key); });
    test.levels.push_back(level);
  }
  if (auto wall = root.OptionalTable("wall")) test.wall = Zip(*wall, "sigma", "tau", unit);
  ValidateWall(test);
  root.RejectUnknownKeys();
  return test;
}

ShearTest FromCsv(const CsvTable& csv, const std::string& source) {
  InputLocation where{source, 0};
  ShearTest test;
  test.where = where;
  if (csv.units.empty())
    FailAt(where, "unit row", "(missing)",
           "a unit row under the header is required, e.g. \"-,-,kPa,kPa,kg/m^3\"");
  const auto c_level = csv.Column("level", source), c_point = csv.Column("point", source);
  const auto c_sigma = csv.Column("sigma", source), c_tau = csv.Column("tau", source);
  const double unit_sigma = StressUnitToPascal(csv.units[c_sigma], where, "sigma unit");
  const double unit_tau = StressUnitToPascal(csv.units[c_tau], where, "tau unit");
  std::optional<std::size_t> c_rho;
  for (std::size_t j = 0; j < csv.columns.size(); ++j)
    if (csv.columns[j] == "bulk_density") c_rho = j;
  if (c_rho && csv.units[*c_rho] != "kg/m^3")
    FailAt(where, "bulk_density unit", csv.units[*c_rho], "must be kg/m^3");
  std::map<int, ConsolidationLevel> levels;
  std::map<int, std::map<int, StressPoint>> shear;
  std::map<int, bool> has_pre;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const auto& row = csv.rows[r];
    const std::string at = "row " + std::to_string(r + 1);
    const double lv = row[c_level], pt = row[c_point];
    // Checked before the conversion to int: 2147483648 must not wrap to -2147483648.
    if (!(lv >= 0 && lv <= 1e6 && lv == std::floor(lv)))
      FailAt(where, at + " level", Num(lv), "must be an integer in [0, 1000000]");
    if (!(pt >= 0 && pt <= 1e6 && pt == std::floor(pt)))
      FailAt(where, at + " point", Num(pt), "must be an integer in [0, 1000000]");
    const StressPoint p{row[c_sigma] * unit_sigma, row[c_tau] * unit_tau};
    const int l = static_cast<int>(lv), k = static_cast<int>(pt);
    if (l == 0) {
      test.wall.push_back(p);
      continue;
    }
    auto& level = levels[l];
    level.where = where;
    if (k == 0) {
      if (has_pre[l])
        FailAt(where, at + " point", "0", "level " + std::to_string(l) + " has two pre-shear rows");
      has_pre[l] = true;
      level.pre_shear = p;
      if (c_rho && row[*c_rho] != 0) level.bulk_density = row[*c_rho];
    } else {
      if (shear[l].count(k))
        FailAt(where, at + " point", Num(pt),
               "duplicate point number in level " + std::to_string(l));
      shear[l][k] = p;
    }
  }
  if (levels.empty())
    FailAt(where, "level", "(none)", "at least one consolidation level (level >= 1) is required");
  for (auto& [l, level] : levels) {
    if (!has_pre[l])
      FailAt(where, "level " + std::to_string(l), "", "has no pre-shear row (point 0)");
    for (const auto& [k, p] : shear[l]) level.shear.push_back(p);
    ValidateLevel(level, "level " + std::to_string(l) + " ",
                  [&where](const std::string&) { return where; });
    test.levels.push_back(level);
  }
  ValidateWall(test);
  return test;
}

}  // namespace

double StressUnitToPascal(const std::string& unit, const InputLocation& where,
                          const std::string& key) {
  if (unit == "Pa") return 1.0;
  if (unit == "kPa") return 1000.0;
  throw InputError(where, key, unit, "stress unit must be \"Pa\" or \"kPa\"");
}

ShearTest ReadShearTestToml(const std::string& path) {
  return FromToml(InputTable::ParseFile(path));
}

ShearTest ParseShearTestToml(std::string_view text, const std::string& source_name) {
  return FromToml(InputTable::ParseString(text, source_name));
}

ShearTest ReadShearTestCsv(const std::string& path) { return FromCsv(CsvTable::Read(path), path); }

ShearTest ParseShearTestCsv(const std::string& text, const std::string& source_name) {
  return FromCsv(CsvTable::Parse(text, source_name), source_name);
}

ShearTest ReadShearTestFile(const std::string& path) {
  auto ends = [&](const std::string& ext) {
    return path.size() >= ext.size() &&
           path.compare(path.size() - ext.size(), ext.size(), ext) == 0;
  };
  if (ends(".toml")) return ReadShearTestToml(path);
  if (ends(".csv")) return ReadShearTestCsv(path);
  throw InputError(InputLocation{path, 0}, "SHEARTEST", path,
                   "shear-test file must end in .toml or .csv");
}

void ValidateShearTest(const ShearTest& test) {
  if (test.levels.empty())
    FailAt(test.where, "level", "(none)", "at least one consolidation level is required");
  for (std::size_t i = 0; i < test.levels.size(); ++i)
    ValidateLevel(test.levels[i], "level[" + std::to_string(i) + "].",
                  [&](const std::string&) { return test.levels[i].where; });
  ValidateWall(test);
}

}  // namespace silo::tomas::jenike
