// Quantities with units in input files: a key holds either a plain number, taken as SI (angles:
// degrees, as everywhere in files), or a string "<number> <unit>", e.g. "20 mm", "3 GPa",
// "17.1 uPa s". A unit of the wrong dimension ("20 kg" for a length) or an unknown unit is an
// InputError that lists the units accepted for that key.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "silo/core/input_table.hpp"

namespace silo {

enum class Dimension {
  kLength,
  kAngle,
  kTime,
  kVelocity,
  kPressure,
  kEnergyDensity,
  kDensity,
  kViscosity,
  kEnergy,
  kDimensionless
};

/// Parses "<number> <unit>" for the dimension; returns the SI value (angles in degrees), or an
/// error message in *error and std::nullopt.
std::optional<double> ParseQuantity(std::string_view text, Dimension dimension, std::string* error);

/// Reads `key` as a quantity (see above); default_value (SI) when absent.
double ReadQuantity(const InputTable& table, std::string_view key, Dimension dimension,
                    double default_value);
std::optional<double> ReadOptionalQuantity(const InputTable& table, std::string_view key,
                                           Dimension dimension);

}  // namespace silo
