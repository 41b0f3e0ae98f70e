// Reading LIGGGHTS back without LIGGGHTS: a dump fixture read back exactly, malformed dumps
// refused with file, line and column, the import of synthetic frames (a column of spheres
// falling through the outlet at constant speed) into silo's outputs, and the import of a real run
// that LIGGGHTS wrote (tests/data/liggghts/tiny_run, README.md there).
#include "silo/hopper/liggghts_import.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "silo/core/atomic_file.hpp"
#include "silo/core/csv.hpp"
#include "silo/core/error.hpp"
#include "silo/hopper/liggghts_export.hpp"
#include "silo/hopper/run_record.hpp"
#include "silo/hopper/scene_io.hpp"
#include "silo/studies/study.hpp"

namespace silo::hopper {
namespace {

using namespace silo::studies;  // the study that drives these runs

namespace fs = std::filesystem;
const std::string kData = std::string(SILO_TEST_DATA_DIR) + "/liggghts/";

TEST(LiggghtsDump, FixtureReadsBackExactly) {
  const LiggghtsDumpFrame f = ReadLiggghtsDump(kData + "frame_fixture.dump");
  EXPECT_EQ(f.step, 12000);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f.id, (std::vector<std::uint32_t>{0, 6, 1499}));
  // Every value is the nearest double to the decimal in the file (from_chars is exact).
  EXPECT_EQ(f.x, (std::vector<double>{0.00123456789012345, -0.004, 1.5e-05}));
  EXPECT_EQ(f.y, (std::vector<double>{-0.0021, 0.0035, 0}));
  EXPECT_EQ(f.z, (std::vector<double>{0.0155, 2.0000000000000001e-3, -0.00999}));
  EXPECT_EQ(f.vx, (std::vector<double>{1e-3, 0, 0.01}));
  EXPECT_EQ(f.vy, (std::vector<double>{-2.5e-4, 0, 0.02}));
  EXPECT_EQ(f.vz, (std::vector<double>{-0.125, -0.33, -1.1}));
  EXPECT_EQ(f.wx, (std::vector<double>{0, -1.25, 1e+2}));
  EXPECT_EQ(f.wy, (std::vector<double>{0, 2, -1e-2}));
  EXPECT_EQ(f.wz, (std::vector<double>{3.5, 0, 0.5}));
  EXPECT_EQ(f.radius, (std::vector<double>{0.0005, 0.00055, 0.00045}));
  EXPECT_EQ(f.mass,
            (std::vector<double>{6.2308254296197e-07, 8.29323864682383e-07, 4.5422718681928e-07}));
}

TEST(LiggghtsDump, ColumnsInAnyOrder) {
  const std::string text =
      "ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp pp pp\n0 1\n0 1\n0 1\n"
      "ITEM: ATOMS mass radius omegaz omegay omegax vz vy vx z y x type id\n"
      "1 2 3 4 5 6 7 8 9 10 11 1 42\n";
  const LiggghtsDumpFrame f = ParseLiggghtsDump(text, "mem");
  EXPECT_EQ(f.id[0], 41u);
  EXPECT_EQ(f.x[0], 11);
  EXPECT_EQ(f.mass[0], 1);
  EXPECT_EQ(f.wz[0], 3);
}

TEST(LiggghtsDump, MalformedDumpsNameLineAndColumn) {
  const std::string head =
      "ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n";
  const std::string cols = "ITEM: ATOMS id type x y z vx vy vz omegax omegay omegaz radius mass\n";
  auto error_of = [](const std::string& text) -> std::string {
    try {
      ParseLiggghtsDump(text, "f.dump");
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(error_of(head + cols + "1 1 0 0 0 0 0 0 0 0 0 1e-3 1e-6\n").find("file ends"),
            std::string::npos);
  const std::string bad_number =
      error_of(head + cols + "1 1 0 0 0 0 0 0 0 0 0 1e-3 1e-6\n2 1 0 0 x 0 0 0 0 0 0 1e-3 1e-6\n");
  EXPECT_NE(bad_number.find("f.dump:11"), std::string::npos) << bad_number;
  EXPECT_NE(bad_number.find("'z'"), std::string::npos) << bad_number;
  EXPECT_NE(error_of(head + "ITEM: ATOMS id type x y z vx vy vz radius mass\n").find("omegax"),
            std::string::npos);
  EXPECT_NE(error_of(head + cols + "1 1 0 0 0 0 0 0 0 0 0 1e-3\n").find("12 values"),
            std::string::npos);
  EXPECT_NE(error_of(head + cols + "1 1 0 0 nan 0 0 0 0 0 0 1e-3 1e-6\n").find("finite"),
            std::string::npos);
}

// A deck folder as run.sh leaves it, with synthetic frames: spheres on the axis, spaced 2 mm,
// falling at 0.1 m/s through the outlet; each crosses z = 0 once.
TEST(LiggghtsImport, SyntheticFramesGiveSilosOutputs) {
  const fs::path root = fs::temp_directory_path() / "silo_liggghts_import_test";
  fs::remove_all(root);
  const std::string deck_dir = (root / "deck").string(), run_dir = (root / "run").string();
  HopperScene scene =
      ReadScene(std::string(SILO_SOURCE_DIR) + "/studies/scenes/small_free_flowing.toml");
  scene.fill.count = 40;
  scene.discharge.end = DischargeEnd::kTime;
  scene.discharge.max_time = 0.1;
  // The import reads scene.toml (below) and the deck's silo_deck.json: keep them consistent.
  LiggghtsExportOptions o;
  o.facets = 12;
  const LiggghtsDeck deck = ExportLiggghtsDeck(scene, o);
  WriteLiggghtsDeck(deck, deck_dir);
  std::string toml = ReadFile(deck_dir + "/scene.toml");
  auto replace = [&](const std::string& a, const std::string& b) {
    toml.replace(toml.find(a), a.size(), b);
  };
  replace("count = 1500", "count = 40");
  replace("end = \"empty\"", "end = \"time\"");
  replace("max_time = 0.6", "max_time = 0.1");
  WriteFileAtomically(deck_dir + "/scene.toml", toml);
  const double dt = deck.time_step;
  const nlohmann::json info = nlohmann::json::parse(ReadFile(deck_dir + "/silo_deck.json"));
  const std::int64_t s = info["sample_steps"].get<std::int64_t>();
  const std::int64_t open = 100 * s;
  WriteFileAtomically(deck_dir + "/open_step.txt", fmt::format("{}\n", open));
  WriteFileAtomically(deck_dir + "/settled.txt", "1\n");
  WriteFileAtomically(deck_dir + "/done.txt", "done\n");
  WriteFileAtomically(deck_dir + "/wall_time.json",
                      "{\"processes\": 2, \"wall_time_s\": 12.5, \"exit_status\": 0}\n");
  const double v = 0.1, r = 5e-4, m = 1190 * 4.0 / 3.0 * M_PI * r * r * r;
  const int n = 20;
  double crossed_mass = 0;
  for (int k = 0;; ++k) {
    const std::int64_t step = open + k * s;
    const double t = double(k * s) * dt;
    if (k > 60) break;  // frames beyond silo's end are ignored, as after a deck's late stop
    std::string text = fmt::format(
        "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n"
        "ITEM: ATOMS id type x y z vx vy vz omegax omegay omegaz radius mass\n",
        step, n);
    for (int i = 0; i < n; ++i)
      text += fmt::format("{} 1 0 0 {:.17g} 0 0 {} 0 0 0 {} {:.17g}\n", i + 1,
                          1e-3 + 2e-3 * i - v * t, -v, r, m);
    WriteFileAtomically(deck_dir + fmt::format("/frames/frame_{}.dump", step), text);
  }
  // silo's end: the first sample at t >= max_time - interval/2.
  const double interval = double(s) * dt;
  const auto samples = std::size_t(std::ceil((0.1 - 0.5 * interval) / interval));
  const double t_end = double(samples) * interval;
  for (int i = 0; i < n; ++i)
    if (1e-3 + 2e-3 * i - v * t_end < 0) crossed_mass += m;
  const RunSummary summary = ImportLiggghtsRun(deck_dir, run_dir);
  EXPECT_EQ(summary.end_reason, "max_time reached");
  EXPECT_NEAR(summary.discharged_mass, crossed_mass, 1e-15);
  EXPECT_DOUBLE_EQ(summary.wall_time_s, 12.5);
  const CsvTable ts = CsvTable::Read(run_dir + "/timeseries.csv");
  EXPECT_EQ(ts.columns, (std::vector<std::string>{"t", "v_outlet", "mass_flow", "discharged_mass",
                                                  "particles_left", "outlet_solid_fraction",
                                                  "v_mean_axial", "particles_in_zone"}));
  ASSERT_EQ(ts.rows.size(), samples);
  EXPECT_NEAR(ts.rows.back()[0], t_end, 1e-9);  // CSV keeps 10 digits
  EXPECT_NEAR(ts.rows[3][1], v, 1e-12);         // every particle in the zone falls at v
  EXPECT_NEAR(ts.rows[3][6], v, 1e-12);
  const nlohmann::json j = nlohmann::json::parse(ReadFile(run_dir + "/summary.json"));
  EXPECT_EQ(j["engine"], "liggghts");
  EXPECT_EQ(j["liggghts"]["processes"], 2);
  EXPECT_EQ(j["liggghts"]["facets"], 12);
  EXPECT_EQ(j["settle_steps"], open);
  EXPECT_EQ(ReadRunRecordIn(run_dir).engine, "liggghts");  // the one run record reads it
  for (const char* f : {"radial_profile.csv", "fields_t0.0500.csv", "particles.pvd",
                        "particles_00000.vtu", "particles_00001.vtu", "hopper.vtp"})
    EXPECT_TRUE(fs::exists(fs::path(run_dir) / f)) << f;
  // A gap in the frames is refused, naming the frame.
  fs::remove(fs::path(deck_dir) / fmt::format("frames/frame_{}.dump", open + 3 * s));
  EXPECT_THROW(ImportLiggghtsRun(deck_dir, run_dir), Error);
}

TEST(LiggghtsImport, UnfinishedRunIsAnError) {
  const fs::path dir = fs::temp_directory_path() / "silo_liggghts_unfinished";
  fs::remove_all(dir);
  const LiggghtsDeck deck = ExportLiggghtsDeck(
      ReadScene(std::string(SILO_SOURCE_DIR) + "/studies/scenes/small_free_flowing.toml"), {});
  WriteLiggghtsDeck(deck, dir.string());
  try {
    ImportLiggghtsRun(dir.string(), (dir / "run").string());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("did not finish"), std::string::npos) << e.what();
  }
}

// Study files choose the engine; a LIGGGHTS run is cached apart from silo's run of the same scene.
TEST(LiggghtsStudy, EngineKeysAreReadAndKeyTheCache) {
  const fs::path dir = fs::temp_directory_path() / "silo_liggghts_study";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string scene =
      std::string(SILO_SOURCE_DIR) + "/studies/scenes/small_free_flowing.toml";
  auto study = [&](const std::string& extra) {
    WriteFileAtomically(
        (dir / "s.toml").string(),
        fmt::format("scene = \"{}\"\n{}\n[[case]]\nname = \"a\"\ncohesion_energy_density = 0\n",
                    scene, extra));
    return ReadStudy((dir / "s.toml").string());
  };
  EXPECT_EQ(study("").engine.name, "silo");
  const Study s = study("engine = \"liggghts\"\nprocesses = 4\nallow_missing = [\"drag\"]");
  EXPECT_EQ(s.engine.name, "liggghts");
  EXPECT_EQ(s.engine.processes, 4);
  EXPECT_EQ(s.engine.allow_missing, std::vector<std::string>{"drag"});
  EXPECT_NE(RunDirOf(s.base, "runs", s.engine), RunDirOf(s.base, "runs"));
  EXPECT_THROW(study("engine = \"lammps\""), InputError);
  EXPECT_THROW(study("engine = \"liggghts\"\nallow_missing = [\"gravity\"]"), InputError);
}

// The frames of a run LIGGGHTS 3.8 wrote from the exporter's own deck (tests/data/liggghts/
// tiny_run: 40 spheres, 11 frames from the opening to max_time): every frame parses, and the
// imported series is what the frames say, measured here from the dump text itself with the
// scene's definitions: sample k at step open + 447 k, t = 447 k dt (dt from silo_deck.json); the
// outlet velocity the mean -vz of the spheres in the outlet zone (the disc of the 6 mm outlet,
// 0 <= z < 1.5 d: zone_height = 1.5); the discharged mass that of the spheres below the outlet
// plane z = 0 (the sink is further down: none is removed by then). Tolerances: the series is
// written with 10 significant digits (timeseries.csv), so 1e-9 relative and 1e-12 m/s.
TEST(LiggghtsImport, ARealLiggghtsRunMeasuresAsItsFramesSay) {
  const std::string deck = kData + "tiny_run";
  const std::vector<std::string> frames = ListLiggghtsFrames(deck);
  ASSERT_EQ(frames.size(), 11u);
  for (const std::string& f : frames) EXPECT_EQ(ReadLiggghtsDump(f).size(), 40u) << f;
  const std::string out = (fs::temp_directory_path() / "silo_liggghts_real_import").string();
  fs::remove_all(out);
  const RunSummary s = ImportLiggghtsRun(deck, out);
  EXPECT_TRUE(s.completed);
  EXPECT_EQ(s.particles, 40u);
  EXPECT_EQ(s.end_reason, "max_time reached");
  const auto deck_json = nlohmann::json::parse(ReadFile(deck + "/silo_deck.json"));
  const double dt = deck_json.at("time_step").get<double>();
  const auto open_step = std::stoll(ReadFile(deck + "/open_step.txt"));
  const CsvTable ts = CsvTable::Read(out + "/timeseries.csv");
  ASSERT_EQ(ts.rows.size(), 10u);
  double discharged = 0;
  for (std::size_t k = 1; k <= ts.rows.size(); ++k) {
    // The dump text, read without the reader under test: 9 header lines, then one sphere a line
    // (id type x y z vx vy vz omegax omegay omegaz radius mass).
    const std::string path =
        deck + "/frames/frame_" + std::to_string(open_step + 447 * std::int64_t(k)) + ".dump";
    std::istringstream in(ReadFile(path));
    std::string line;
    for (int i = 0; i < 9; ++i) std::getline(in, line);
    double v_sum = 0, below = 0;
    int in_zone = 0;
    while (std::getline(in, line)) {
      std::istringstream row(line);
      double id, type, x, y, z, vx, vy, vz, wx, wy, wz, radius, mass;
      if (!(row >> id >> type >> x >> y >> z >> vx >> vy >> vz >> wx >> wy >> wz >> radius >> mass))
        continue;
      if (z < 0) below += mass;
      if (z >= 0 && z < 1.5e-3 && std::hypot(x, y) < 3e-3) {
        v_sum -= vz;
        ++in_zone;
      }
    }
    const auto& row = ts.rows[k - 1];
    EXPECT_NEAR(row[0], 447.0 * double(k) * dt, 1e-9 * row[0]) << "sample " << k;
    const double v = in_zone > 0 ? v_sum / in_zone : 0.0;
    EXPECT_NEAR(row[1], v, 1e-9 * std::abs(v) + 1e-12) << "sample " << k;
    EXPECT_NEAR(row[3], below, 1e-9 * below + 1e-20) << "sample " << k;
    EXPECT_EQ(row[7], double(in_zone)) << "sample " << k;
    discharged = below;
  }
  EXPECT_NEAR(s.discharged_mass, discharged, 1e-12 * discharged);
  EXPECT_GT(discharged, 0.0);  // the run did discharge: 34 of 40 spheres by max_time
  fs::remove_all(out);
}

// Issue 38: a count the file cannot hold (1e15 was std::bad_alloc) and a repeated atom id (two
// spheres merged into one) are refused with file:line and the column.
TEST(LiggghtsDump, AbsurdCountAndRepeatedIdsAreRefusedWithLine) {
  const std::string cols = "ITEM: ATOMS id type x y z vx vy vz omegax omegay omegaz radius mass\n";
  auto dump = [&](const std::string& count, const std::string& atoms) {
    return "ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n" + count +
           "\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n" + cols + atoms;
  };
  const std::string atom1 = "1 1 0 0 0 0 0 0 0 0 0 1e-3 1e-6\n";
  try {
    ParseLiggghtsDump(dump("1000000000000000", atom1), "f.dump");
    FAIL() << "NUMBER OF ATOMS = 1e15 accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "NUMBER OF ATOMS");
    EXPECT_EQ(e.where().line, 4);
  }
  try {
    ParseLiggghtsDump(dump("3", atom1 + "2 1 0 0 0 0 0 0 0 0 0 1e-3 1e-6\n" + atom1), "f.dump");
    FAIL() << "a repeated atom id accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "id");
    EXPECT_EQ(e.where().line, 12);
    EXPECT_NE(std::string(e.what()).find("line 10"), std::string::npos) << e.what();
  }
}

// Issue 38: a per-atom mass that is not the scene's material over the sphere's volume (1e308
// made the discharged mass infinite) is refused with the frame's file:line.
TEST(LiggghtsImport, NonPhysicalMassIsRefusedWithFileAndLine) {
  const fs::path deck = fs::temp_directory_path() / "silo_liggghts_bad_mass";
  fs::remove_all(deck);
  fs::copy(kData + "tiny_run", deck, fs::copy_options::recursive);
  const std::string frame = (deck / "frames/frame_18774.dump").string();
  std::string text = ReadFile(frame);
  const std::size_t line11 = [&] {  // the start of line 11 (the second atom)
    std::size_t at = 0;
    for (int l = 1; l < 11; ++l) at = text.find('\n', at) + 1;
    return at;
  }();
  const std::size_t end = text.find('\n', line11);
  std::string line = text.substr(line11, end - line11);
  while (!line.empty() && line.back() == ' ') line.pop_back();
  line = line.substr(0, line.rfind(' ') + 1) + "1e308";  // the mass column is the last
  text.replace(line11, end - line11, line);
  WriteFileAtomically(frame, text);
  try {
    ImportLiggghtsRun(deck.string(), (deck / "out").string());
    FAIL() << "a mass of 1e308 was imported";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "mass");
    EXPECT_EQ(e.where().file, frame);
    EXPECT_EQ(e.where().line, 11);
  }
  fs::remove_all(deck);
}

}  // namespace
}  // namespace silo::hopper
