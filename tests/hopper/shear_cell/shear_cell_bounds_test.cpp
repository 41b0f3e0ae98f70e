// Issue 38: shear-cell inputs that overflowed the step counts (std::llround of 1e300), ran without
// bound (a cell 700 d wide) or measured nothing (a count of 1) are refused with the file and key,
// before the first DEM step. Each case edits tests/data/hopper/tiny_shear.toml in a temp folder.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "silo/core/atomic_file.hpp"
#include "silo/core/error.hpp"
#include "silo/hopper/shear_cell.hpp"
#include "silo/hopper/shear_cell_io.hpp"

namespace silo::hopper {
namespace {

namespace fs = std::filesystem;

// tiny_shear.toml with `line` replaced by `replacement`, written beside its hopper scene.
std::string Edited(const std::string& line, const std::string& replacement) {
  const fs::path dir =
      fs::temp_directory_path() / ("silo_shear_bounds_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string data = std::string(SILO_TEST_DATA_DIR) + "/hopper/";
  fs::copy_file(data + "tiny_cohesive.toml", dir / "tiny_cohesive.toml",
                fs::copy_options::overwrite_existing);
  std::string text = ReadFile(data + "tiny_shear.toml");
  const std::size_t at = text.find(line);
  EXPECT_NE(at, std::string::npos) << line;
  if (at != std::string::npos) text.replace(at, line.size(), replacement);
  const std::string path = (dir / "edited.toml").string();
  std::ofstream(path, std::ios::trunc) << text;
  return path;
}

struct Bad {
  const char* line;
  const char* replacement;
  const char* key;
};

TEST(ShearCellBounds, HugeTimesStrainsAndRatesAreRefusedBeforeAnyStep) {
  const std::vector<Bad> bad = {
      {"inertial_number = 1e-2", "inertial_number = 1e-300", "procedure.inertial_number"},
      {"servo_wave_times = 10", "servo_wave_times = 1e300", "procedure.servo_wave_times"},
      {"relax_servo_times = 3", "relax_servo_times = 1e300", "procedure.relax_servo_times"},
      {"strain_per_point = 0.1", "strain_per_point = 1e300", "wall_test.strain_per_point"},
      {"[procedure]", "[procedure]\nmax_consolidation_time = 1e300",
       "procedure.max_consolidation_time"},
      // Too short to be read (scripts/fuzz: a pre-shear of 1e-20 strain had no sample, and
      // printed tau/sigma = nan): each phase needs the samples its result is read from.
      {"pre_shear_strain = 0.15", "pre_shear_strain = 1e-20", "procedure.pre_shear_strain"},
      {"failure_strain = 0.06", "failure_strain = 1e-20", "procedure.failure_strain"},
      {"strain_per_point = 0.1", "strain_per_point = 1e-20", "wall_test.strain_per_point"},
  };
  for (const Bad& b : bad) {
    try {
      const ShearCellScene scene = ReadShearCellScene(Edited(b.line, b.replacement));
      RunShearTests(scene, {});
      ADD_FAILURE() << b.replacement << ": the shear test ran";
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), b.key) << e.what();
      EXPECT_NE(std::string(e.what()).find("edited.toml"), std::string::npos) << e.what();
    }
  }
}

TEST(ShearCellBounds, CellSizeBoundsTheParticlesAndACountFillsTheCell) {
  const std::vector<Bad> bad = {
      {"width = 4", "width = 700", "cell.width"},
      {"width = 4", "width = 1e300", "cell.width"},
      {"seed = 1", "seed = 1\ncount = 1", "cell.count"},
  };
  for (const Bad& b : bad) {
    try {
      ReadShearCellScene(Edited(b.line, b.replacement));
      ADD_FAILURE() << b.replacement << ": accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), b.key) << e.what();
      EXPECT_NE(std::string(e.what()).find("edited.toml"), std::string::npos) << e.what();
    }
  }
  // The shipped sizes stay valid: a count that fills the 4 x 4 cell 5 d high.
  EXPECT_NO_THROW(ReadShearCellScene(Edited("seed = 1", "seed = 1\ncount = 92")));
}

}  // namespace
}  // namespace silo::hopper
