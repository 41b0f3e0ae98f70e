// Regression answer: ff over a (shape, phi_e, phi_x, theta) grid, committed in
// tests/data/jenike/ff_table.csv. Regenerate it (after a deliberate change of the solver) with
//   build/bin/silo jenike --write-ff-table tests/data/jenike/ff_table.csv
// and review the diff (docs/jenike.md). The oracle tests in radial_stress_field_test.cpp are the
// verification; this table only guards against unintended changes.
#include <gtest/gtest.h>

#include <cmath>

#include "silo/core/constants.hpp"
#include "silo/core/csv.hpp"
#include "silo/tomas/flow_factor.hpp"

namespace silo::tomas::jenike {
namespace {

TEST(FlowFactorTable, MatchesCommittedAnswer) {
  const CsvTable table = CsvTable::Read(std::string(SILO_TEST_DATA_DIR) + "/jenike/ff_table.csv");
  const auto m = table.Column("m"), pe = table.Column("phi_e_deg"), px = table.Column("phi_x_deg");
  const auto th = table.Column("half_angle_deg"), ff = table.Column("flow_factor");
  ASSERT_GE(table.rows.size(), 100u);
  int with_field = 0;
  for (const auto& row : table.rows) {
    const auto shape = row[m] == 1 ? HopperShape::kCone : HopperShape::kWedge;
    const auto got =
        ComputeFlowFactor(shape, DegToRad(row[pe]), DegToRad(row[px]), DegToRad(row[th]));
    const std::string where = "m=" + std::to_string(row[m]) + " phi_e=" + std::to_string(row[pe]) +
                              " phi_x=" + std::to_string(row[px]) +
                              " theta=" + std::to_string(row[th]);
    if (row[ff] == 0) {
      EXPECT_FALSE(got) << where << " now has a field";
      continue;
    }
    ++with_field;
    ASSERT_TRUE(got) << where << " lost its field";
    // 1e-6 relative: the table holds 10 significant digits and the solver converges s(0) to 1e-12
    // with ODE tolerances 1e-10, so only a change of the method (or of libm by far more than its
    // last bits) can move ff by this much.
    EXPECT_NEAR(got->flow_factor, row[ff], 1e-6 * row[ff]) << where;
  }
  EXPECT_GE(with_field, 100);
}

TEST(FlowFactorTable, GeneratorReproducesTheGrid) {
  // The generator behind --write-ff-table emits the same grid as the committed file.
  const CsvTable table = CsvTable::Read(std::string(SILO_TEST_DATA_DIR) + "/jenike/ff_table.csv");
  const auto rows = ComputeFlowFactorTable();
  ASSERT_EQ(rows.size(), table.rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].shape == HopperShape::kCone ? 1.0 : 0.0, table.rows[i][0]);
    EXPECT_NEAR(RadToDeg(rows[i].phi_e), table.rows[i][1], 1e-9);
    EXPECT_NEAR(RadToDeg(rows[i].half_angle), table.rows[i][3], 1e-9);
  }
}

}  // namespace
}  // namespace silo::tomas::jenike
