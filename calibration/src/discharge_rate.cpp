#include "silo/calibration/discharge_rate.hpp"

#include <algorithm>
#include <cmath>

#include "silo/calibration/tomas_fit.hpp"
#include "silo/core/csv.hpp"
#include "silo/core/error.hpp"

namespace silo::calibration {

DischargeCurve ReadDischargeCurve(const std::string& path, const std::string& time_column,
                                  const std::string& mass_column) {
  const CsvTable table = CsvTable::Read(path);
  const std::size_t jt = table.Column(time_column, path);
  const std::size_t jm = table.Column(mass_column, path);
  const double ft = table.UnitFactor(jt, path, {{"s", 1.0}, {"ms", 1e-3}});
  const double fm = table.UnitFactor(jm, path, {{"kg", 1.0}, {"g", 1e-3}});
  const int header_lines = table.units.empty() ? 1 : 2;
  DischargeCurve c;
  c.source = path;
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    const double t = table.rows[i][jt] * ft, m = table.rows[i][jm] * fm;
    const InputLocation where{path, static_cast<int>(i) + 1 + header_lines};
    if (!c.t.empty() && t <= c.t.back())
      throw InputError(where, time_column, std::to_string(table.rows[i][jt]),
                       "time must be ascending");
    if (!c.mass.empty() && m < c.mass.back())
      throw InputError(where, mass_column, std::to_string(table.rows[i][jm]),
                       "the cumulative discharged mass must not decrease");
    c.t.push_back(t);
    c.mass.push_back(m);
  }
  return c;
}

BulkRate BulkMassFlow(const DischargeCurve& curve, double lower, double upper) {
  if (!(lower >= 0 && lower < upper && upper <= 1))
    throw InvalidParameters("BulkMassFlow: need 0 <= lower < upper <= 1, got " +
                            std::to_string(lower) + ", " + std::to_string(upper));
  BulkRate r;
  r.final_mass = curve.mass.empty() ? 0.0 : *std::max_element(curve.mass.begin(), curve.mass.end());
  if (!(r.final_mass > 0))
    throw CalibrationError(curve.source +
                           ": nothing was discharged, so there is no bulk discharge rate");
  std::vector<double> t, m;
  for (std::size_t i = 0; i < curve.t.size(); ++i)
    if (curve.mass[i] >= lower * r.final_mass && curve.mass[i] <= upper * r.final_mass) {
      t.push_back(curve.t[i]);
      m.push_back(curve.mass[i]);
    }
  r.points = static_cast<int>(t.size());
  if (r.points < 4)
    throw CalibrationError(
        curve.source + ": only " + std::to_string(r.points) + " samples between " +
        std::to_string(lower) + " and " + std::to_string(upper) +
        " of the discharged mass; at least 4 are needed (write the timeseries more often)");
  const double n = r.points;
  double mt = 0, mm = 0;
  for (int i = 0; i < r.points; ++i) {
    mt += t[i] / n;
    mm += m[i] / n;
  }
  double stt = 0, stm = 0;
  for (int i = 0; i < r.points; ++i) {
    stt += (t[i] - mt) * (t[i] - mt);
    stm += (t[i] - mt) * (m[i] - mm);
  }
  if (!(stt > 0)) throw CalibrationError(curve.source + ": the bulk-rate window has zero duration");
  r.rate = stm / stt;
  double sse = 0;
  for (int i = 0; i < r.points; ++i) sse += std::pow(m[i] - mm - r.rate * (t[i] - mt), 2);
  r.standard_error = std::sqrt(sse / (n - 2) / stt);
  r.t_begin = t.front();
  r.t_end = t.back();
  return r;
}

}  // namespace silo::calibration
