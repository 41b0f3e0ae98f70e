#include "silo/core/csv.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "silo/core/atomic_file.hpp"
#include "silo/core/error.hpp"

namespace silo {
namespace {

TEST(Csv, ParsesHeaderUnitRowAndComments) {
  const auto t = CsvTable::Parse("# a comment\nt,v\ns,m/s\n0,0\n0.1,0.25\n", "c.csv");
  ASSERT_EQ(t.columns.size(), 2u);
  ASSERT_EQ(t.units.size(), 2u);
  EXPECT_EQ(t.units[1], "m/s");
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_DOUBLE_EQ(t.ColumnValues("v")[1], 0.25);
}

TEST(Csv, RejectsNanRaggedRowsAndMissingColumn) {
  EXPECT_THROW(CsvTable::Parse("t,v\n0,nan\n", "c.csv"), InputError);
  EXPECT_THROW(CsvTable::Parse("t,v\n0,1,2\n", "c.csv"), InputError);
  const auto t = CsvTable::Parse("t,v\n0,1\n", "c.csv");
  EXPECT_THROW(t.Column("v_outlet", "c.csv"), InputError);
  try {
    CsvTable::Parse("t,v\n0,1\n0.2,x\n", "c.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().line, 3);
    EXPECT_EQ(e.key(), "v");
  }
}

TEST(Csv, WriterRoundTripsFullPrecisionAtomically) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "silo_csv_test/x.csv").string();
  CsvWriter w({"a", "b"});
  w.AddRow({0.1234567890123, -2e-300});
  w.Write(path);
  const auto t = CsvTable::Read(path);
  EXPECT_NEAR(t.rows[0][0], 0.1234567890123, 1e-10);
  EXPECT_THROW(w.AddRow({1.0}), Error);
  for (const auto& e :
       std::filesystem::directory_iterator(std::filesystem::path(path).parent_path()))
    EXPECT_EQ(e.path().filename(), "x.csv") << "temporary file left behind";
}

}  // namespace
}  // namespace silo
