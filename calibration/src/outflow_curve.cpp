#include "silo/calibration/outflow_curve.hpp"

#include <algorithm>
#include <cmath>

#include "silo/core/csv.hpp"
#include "silo/core/error.hpp"

namespace silo::calibration {

OutflowCurveData ReadOutflowCurve(const std::string& path, const CurveColumns& c) {
  const CsvTable table = CsvTable::Read(path);
  const std::size_t jt = table.Column(c.time_column, path);
  const std::size_t jv = table.Column(c.velocity_column, path);
  const double ft = table.UnitFactor(jt, path, {{"s", 1.0}, {"ms", 1e-3}});
  const double fv = table.UnitFactor(jv, path, {{"m/s", 1.0}, {"mm/s", 1e-3}});
  std::optional<std::size_t> js;
  double fs = 1.0;
  if (c.sigma_column) {
    js = table.Column(*c.sigma_column, path);
    fs = table.UnitFactor(*js, path, {{"m/s", 1.0}, {"mm/s", 1e-3}});
  }
  OutflowCurveData data;
  data.source = path;
  const int header_lines = table.units.empty() ? 1 : 2;
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    const auto& row = table.rows[i];
    const double t = row[jt] * ft;
    const InputLocation where{path, static_cast<int>(i) + 1 + header_lines};
    if (!data.t.empty() && t <= data.t.back() && t >= c.t_min && t <= c.t_max)
      throw InputError(where, c.time_column, std::to_string(row[jt]), "time must be ascending");
    if (t < c.t_min || t > c.t_max) continue;
    data.t.push_back(t);
    data.v.push_back(row[jv] * fv);
    if (js) {
      const double s = row[*js] * fs;
      if (!(s > 0))
        throw InputError(where, *c.sigma_column, std::to_string(row[*js]), "must be > 0");
      data.sigma.push_back(s);
    }
  }
  return data;
}

double EstimateNoise(const std::vector<double>& v) {
  if (v.size() < 5) return 0.0;
  std::vector<double> d2;
  d2.reserve(v.size() - 2);
  for (std::size_t i = 1; i + 1 < v.size(); ++i)
    d2.push_back(std::abs(v[i + 1] - 2 * v[i] + v[i - 1]));
  std::nth_element(d2.begin(), d2.begin() + d2.size() / 2, d2.end());
  return 1.4826 * d2[d2.size() / 2] / std::sqrt(6.0);
}

}  // namespace silo::calibration
