#include "silo/core/units.hpp"

#include <charconv>
#include <cmath>
#include <utility>
#include <vector>

namespace silo {

namespace {

using UnitList = std::vector<std::pair<const char*, double>>;

const UnitList& Units(Dimension d) {
  static const UnitList length = {{"m", 1}, {"cm", 1e-2}, {"mm", 1e-3}, {"um", 1e-6}};
  static const UnitList angle = {{"deg", 1}, {"rad", 180.0 / 3.14159265358979323846}};
  static const UnitList time = {{"s", 1}, {"ms", 1e-3}, {"us", 1e-6}, {"ns", 1e-9}};
  static const UnitList velocity = {{"m/s", 1}, {"mm/s", 1e-3}, {"cm/s", 1e-2}};
  static const UnitList pressure = {{"Pa", 1}, {"kPa", 1e3}, {"MPa", 1e6}, {"GPa", 1e9}};
  static const UnitList energy_density = {
      {"J/m^3", 1}, {"kJ/m^3", 1e3}, {"MJ/m^3", 1e6}, {"Pa", 1}};
  static const UnitList density = {{"kg/m^3", 1}, {"g/cm^3", 1e3}};
  static const UnitList viscosity = {{"Pa s", 1}, {"mPa s", 1e-3}, {"uPa s", 1e-6}};
  static const UnitList energy = {
      {"J", 1}, {"mJ", 1e-3}, {"uJ", 1e-6}, {"nJ", 1e-9}, {"pJ", 1e-12}};
  static const UnitList none = {{"", 1}};
  switch (d) {
    case Dimension::kLength:
      return length;
    case Dimension::kAngle:
      return angle;
    case Dimension::kTime:
      return time;
    case Dimension::kVelocity:
      return velocity;
    case Dimension::kPressure:
      return pressure;
    case Dimension::kEnergyDensity:
      return energy_density;
    case Dimension::kDensity:
      return density;
    case Dimension::kViscosity:
      return viscosity;
    case Dimension::kEnergy:
      return energy;
    case Dimension::kDimensionless:
      return none;
  }
  return none;
}

std::string Accepted(Dimension d) {
  std::string list;
  for (const auto& [name, f] : Units(d)) list += (list.empty() ? "" : ", ") + std::string(name);
  return list;
}

}  // namespace

std::optional<double> ParseQuantity(std::string_view text, Dimension dimension,
                                    std::string* error) {
  while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
  double value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec == std::errc() && !std::isfinite(value)) {
    *error = "not finite: must be a finite number";
    return std::nullopt;
  }
  if (ec != std::errc()) {
    *error = "must be a number or \"<number> <unit>\" with unit one of: " + Accepted(dimension);
    return std::nullopt;
  }
  std::string_view unit(ptr, text.data() + text.size() - ptr);
  while (!unit.empty() && unit.front() == ' ') unit.remove_prefix(1);
  while (!unit.empty() && unit.back() == ' ') unit.remove_suffix(1);
  for (const auto& [name, factor] : Units(dimension))
    if (unit == name) {
      if (!std::isfinite(value * factor)) {  // "1e300 GPa": finite as written, inf in SI
        *error = "not finite: overflows in SI units (" + std::string(name) + " x " +
                 std::to_string(factor) + ")";
        return std::nullopt;
      }
      return value * factor;
    }
  *error = "wrong or unknown unit '" + std::string(unit) + "'; use one of: " + Accepted(dimension);
  return std::nullopt;
}

std::optional<double> ReadOptionalQuantity(const InputTable& t, std::string_view key, Dimension d) {
  if (!t.Has(key)) return std::nullopt;
  if (auto s = [&]() -> std::optional<std::string> {
        try {
          return t.OptionalString(key);
        } catch (const InputError&) {
          return std::nullopt;  // not a string: read as a number below
        }
      }()) {
    std::string error;
    if (auto v = ParseQuantity(*s, d, &error)) return v;
    t.Fail(key, error);
  }
  return t.OptionalDouble(key);
}

double ReadQuantity(const InputTable& t, std::string_view key, Dimension d, double default_value) {
  return ReadOptionalQuantity(t, key, d).value_or(default_value);
}

}  // namespace silo
