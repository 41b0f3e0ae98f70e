// The reproducers of the bad-input campaign (issue 16), each a test: scenes that never ended or
// could not be stopped are refused at once with the key and the reason, numbers out of range are
// refused before they narrow or overflow, and a run's checkpoint or packing with a valid checksum
// but wrong content is refused naming the section. Every refusal here comes before any DEM step.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <limits>
#include <regex>
#include <string>
#include <thread>

#include "silo/core/atomic_file.hpp"
#include "silo/core/checkpoint_file.hpp"
#include "silo/core/error.hpp"
#include "silo/core/input_table.hpp"
#include "silo/hopper/hopper_builder.hpp"
#include "silo/hopper/hopper_run.hpp"
#include "silo/hopper/run_record.hpp"
#include "silo/hopper/scene_io.hpp"
#include "test_paths.hpp"

namespace silo::hopper {
namespace {

// A hopper of 40 particles that settles and discharges in about a second of wall time.
const std::string kTiny = R"(name = "tiny"
[hopper]
outlet_diameter = "6 mm"
half_angle = 20.0
cone_height = "8 mm"
wall_material = "wall"
[particles]
diameter = "1 mm"
material = "particle"
[[material]]
name = "particle"
youngs_modulus = "10 MPa"
poisson_ratio = 0.3
density = 1190
[[material]]
name = "wall"
youngs_modulus = "10 MPa"
poisson_ratio = 0.3
density = 1190
[contact]
restitution = 0.5
friction = 0.5
cohesion_model = "none"
[fluid]
model = "none"
[time]
step_fraction = 0.15
[fill]
count = 40
max_settle_time = 0.02
[discharge]
end = "time"
max_time = 0.02
[output]
timeseries_interval = "2 ms"
checkpoint_interval = 0.005
)";

// kTiny with `key = value` replaced (or added to [section] when absent).
std::string With(const std::string& section, const std::string& key, const std::string& value) {
  std::string text = kTiny;
  const std::regex line("\n" + key + " = [^\n]*");
  const std::size_t at = text.find("\n[" + section + "]");
  const std::size_t end = text.find("\n[", at + 1);
  std::string body = text.substr(at, end == std::string::npos ? std::string::npos : end - at);
  if (std::regex_search(body, line))
    body = std::regex_replace(body, line, "\n" + key + " = " + value);
  else
    body += "\n" + key + " = " + value;
  return text.substr(0, at) + body + (end == std::string::npos ? "" : text.substr(end));
}

HopperScene Parse(const std::string& text) {
  return ReadScene(InputTable::ParseString(text, "tiny.toml"));
}

// The scene is refused while read, naming `key` and a rule containing `rule`.
void ExpectRefused(const std::string& text, const std::string& key, const std::string& rule) {
  try {
    Parse(text);
    ADD_FAILURE() << key << ": accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tiny.toml:"), std::string::npos) << e.what();
    EXPECT_NE(e.key().find(key), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(rule), std::string::npos) << e.what();
    EXPECT_LT(std::string(e.what()).size(), 600u) << "message not cut";
  }
}

TEST(Hardening, TinySceneIsValid) { EXPECT_NO_THROW(Parse(kTiny)); }

TEST(Hardening, ScenesThatNeverEndAreRefusedWithTheirReason) {
  ExpectRefused(With("output", "checkpoint_interval", "1e-20"), "checkpoint_interval", ">= 1e-6 s");
  ExpectRefused(With("particles", "diameter", "1e-308"), "diameter", ">= 1e-6 m");
  std::string slot = With("hopper", "shape", "\"slot\"");
  slot = std::regex_replace(slot, std::regex("outlet_diameter = [^\n]*"),
                            "outlet_width = \"6 mm\"\ndepth = \"4 mm\"");
  EXPECT_NO_THROW(Parse(slot));
  ExpectRefused(std::regex_replace(slot, std::regex("diameter = \"1 mm\""), "diameter = 1e-308"),
                "diameter", ">= 1e-6 m");
  ExpectRefused(
      std::regex_replace(slot, std::regex("outlet_width = \"6 mm\""), "outlet_width = 1e308"),
      "outlet_width", "<= 1000 m");
  ExpectRefused(With("hopper", "cone_height", "1e19"), "cone_height", "<= 1000 m");
  ExpectRefused(With("hopper", "cylinder_height", "1e308"), "cylinder_height", "<= 1000 m");
  ExpectRefused(With("hopper", "cylinder_height", "\"20 m\""), "cylinder_height",
                "1e4 particle diameters");
  ExpectRefused(With("time", "step_fraction", "1e-308"), "step_fraction", ">= 1e-4");
  ExpectRefused(With("output", "timeseries_interval", "1e20"), "timeseries_interval", "max_time");
  ExpectRefused(With("output", "snapshot_interval", "1e-20"), "snapshot_interval",
                ">= timeseries_interval");
}

TEST(Hardening, NumbersOutOfRangeAreRefusedBeforeNarrowing) {
  ExpectRefused(With("output", "radial_bins", "4294967297"), "radial_bins", "[1, 10000]");
  ExpectRefused(With("fill", "count", "4294967296"), "count", "[1, 1000000000]");
  ExpectRefused(With("fill", "seed", "-1"), "seed", "[0, ");
  // Overflow in SI units says "not finite", not "must be > 0".
  ExpectRefused(std::regex_replace(kTiny, std::regex("youngs_modulus = \"10 MPa\""),
                                   "youngs_modulus = \"1e300 GPa\""),
                "youngs_modulus", "not finite");
  ExpectRefused(With("discharge", "max_time", "inf"), "max_time", "not finite");
  ExpectRefused(With("discharge", "max_time", "nan"), "max_time", "not finite");
  // A 2 MB value gives a short message.
  ExpectRefused(With("hopper", "wall_material", "\"" + std::string(2'000'000, 'w') + "\""),
                "wall_material", "names no");
}

TEST(Hardening, ACostBeyondTheLimitIsRefusedBeforeTheFill) {
  const HopperScene scene =
      Parse(std::regex_replace(kTiny, std::regex("step_fraction = 0.15"), "step = 1e-14"));
  RunOptions o;
  o.out_dir = testing::OutDir("cost");
  o.progress = false;
  try {
    RunHopper(scene, o);
    ADD_FAILURE() << "accepted";
  } catch (const InvalidParameters& e) {
    EXPECT_NE(std::string(e.what()).find("particle-steps"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--force"), std::string::npos) << e.what();
  }
  // With force the limit is lifted (the model is built; not run here).
  EXPECT_NO_THROW(
      BuildHopper(scene, 1, "", BuildLimits{std::numeric_limits<double>::infinity(), nullptr}));
}

TEST(Hardening, AStopDuringTheFillEndsCleanly) {
  const HopperScene scene = Parse(kTiny);
  std::atomic<bool> stop{true};
  EXPECT_THROW(BuildHopper(scene, 1, "", BuildLimits{kMaxParticleSteps, &stop}), Interrupted);
}

TEST(Hardening, WallValuesApplyWhenTheWallsShareTheParticleMaterial) {
  std::string text = std::regex_replace(kTiny, std::regex("wall_material = \"wall\""),
                                        "wall_material = \"particle\"");
  text = std::regex_replace(
      text, std::regex("cohesion_model = \"none\""),
      "cohesion_model = \"none\"\n[contact.wall]\nfriction = 0.1\nrestitution = 0.3");
  const HopperScene scene = Parse(text);
  const HopperModel model = BuildHopper(scene, 1);
  const dem::Simulation& sim = *model.simulation;
  const std::uint16_t wall = sim.walls()[0].material();
  EXPECT_NE(wall, 0);  // a copy of the particle material for the walls
  EXPECT_EQ(sim.materials().properties(0, wall).friction, 0.1);
  EXPECT_EQ(sim.materials().properties(0, wall).restitution, 0.3);
  EXPECT_EQ(sim.materials().properties(0, 0).friction, 0.5);
}

// --- a run's checkpoint and packing ---------------------------------------------------------

class RunCheckpoint : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new HopperScene(Parse(kTiny));
    // A folder of this process's own: ctest runs each test of the suite as a process of its
    // own, in parallel, and a shared folder let one process's run overwrite the other's.
    dir_ = new std::string(
        testing::OutDir("corrupt_checkpoint_" + std::to_string(static_cast<long>(::getpid()))));
    const RunSummary s = RunHopper(*scene_, OptionsIn(*dir_));
    ASSERT_TRUE(s.completed) << s.end_reason;
    good_ = new CheckpointFile(CheckpointFile::Read(*dir_ + "/checkpoint.bin"));
    uninterrupted_ = new RunSummary(s);
    uninterrupted_series_ = new std::string(ReadFile(*dir_ + "/timeseries.csv"));
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(std::filesystem::path(*dir_).parent_path());
    delete scene_;
    delete dir_;
    delete good_;
    delete uninterrupted_;
    delete uninterrupted_series_;
  }
  // A quiet run in `dir`, resuming from its checkpoint if `resume`.
  static RunOptions OptionsIn(const std::string& dir, bool resume = false) {
    RunOptions o;
    o.out_dir = dir;
    o.progress = false;
    o.resume = resume;
    return o;
  }
  // Resuming from the good checkpoint changed by `edit` is refused naming `section`.
  void ExpectRefused(const std::string& section, const std::function<void(CheckpointFile&)>& edit) {
    CheckpointFile bad = *good_;
    edit(bad);
    bad.Write(*dir_ + "/checkpoint.bin");  // a valid checksum
    try {
      RunHopper(*scene_, OptionsIn(*dir_, true));
      ADD_FAILURE() << section << ": accepted";
    } catch (const CheckpointError& e) {
      EXPECT_EQ(e.section(), section) << e.what();
      EXPECT_NE(std::string(e.what()).find("checkpoint.bin"), std::string::npos) << e.what();
    }
  }
  static HopperScene* scene_;
  static std::string* dir_;
  static CheckpointFile* good_;
  static RunSummary* uninterrupted_;          // the fixture's run, which never stopped
  static std::string* uninterrupted_series_;  // its timeseries.csv
};
HopperScene* RunCheckpoint::scene_ = nullptr;
std::string* RunCheckpoint::dir_ = nullptr;
CheckpointFile* RunCheckpoint::good_ = nullptr;
RunSummary* RunCheckpoint::uninterrupted_ = nullptr;
std::string* RunCheckpoint::uninterrupted_series_ = nullptr;

// A resumed run ends as the run that never stopped, bit for bit (a restart is bit-identical:
// tests/hopper/restart_test.sh), in its results and in the time series it writes.
void ExpectSameResult(const RunSummary& resumed, const RunSummary& whole, const std::string& dir,
                      const std::string& series, const std::string& what) {
  EXPECT_TRUE(resumed.completed) << what;
  EXPECT_EQ(resumed.end_reason, whole.end_reason) << what;
  EXPECT_EQ(resumed.steps, whole.steps) << what;
  EXPECT_EQ(resumed.particles, whole.particles) << what;
  EXPECT_EQ(resumed.discharged_mass, whole.discharged_mass) << what;
  EXPECT_EQ(resumed.remaining_mass, whole.remaining_mass) << what;
  EXPECT_EQ(resumed.v_outlet_steady, whole.v_outlet_steady) << what;
  EXPECT_EQ(resumed.mass_flow_steady, whole.mass_flow_steady) << what;
  EXPECT_EQ(resumed.t76_measured, whole.t76_measured) << what;
  EXPECT_EQ(resumed.arched, whole.arched) << what;
  EXPECT_EQ(ReadFile(dir + "/timeseries.csv"), series) << what;
}

// The run's scalar fields in the order of the old positional "run.scalars" array.
const char* const kScalarNames[] = {
    "phase",          "settled",          "settle_time",     "settle_steps", "t_open",
    "initial_mass",   "removed_before",   "next_checkpoint", "next_field",   "next_snapshot",
    "snapshot_index", "wall_time_before", "particle_steps",  "pending_steps"};

// The good checkpoint as an older build wrote it: the scalars in one positional array.
void ToPositionalScalars(CheckpointFile& f, std::size_t count = std::size(kScalarNames)) {
  std::vector<double> v;
  for (std::size_t i = 0; i < std::size(kScalarNames); ++i) {
    const std::string name = std::string("run.") + kScalarNames[i];
    if (i < count) v.push_back(f.Double(name));
    f.Remove(name);
  }
  f.PutDoubles("run.scalars", v);
}

TEST_F(RunCheckpoint, WrongContentIsRefusedNamingTheSection) {
  ASSERT_GT(good_->Doubles("run.ts").size(), 2u);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ExpectRefused("run.phase", [](auto& f) { f.PutDouble("run.phase", 7); });       // unknown phase
  ExpectRefused("run.t_open", [&](auto& f) { f.PutDouble("run.t_open", nan); });  // NaN t_open
  ExpectRefused("run.next_checkpoint", [](auto& f) { f.PutDouble("run.next_checkpoint", -1); });
  ExpectRefused("run.next_field",
                [](auto& f) { f.PutDouble("run.next_field", 1e9); });  // past field_times
  ExpectRefused("run.pending_steps", [](auto& f) { f.PutDouble("run.pending_steps", 1e12); });
  ExpectRefused("run.settled", [](auto& f) { f.Remove("run.settled"); });  // missing field
  ExpectRefused("run.one_thread_steps", [](auto& f) { f.PutDouble("run.one_thread_steps", 0.5); });
  // The positional array of older checkpoints: checked the same way, naming it.
  ExpectRefused("run.scalars", [](auto& f) {
    ToPositionalScalars(f);
    auto v = f.Doubles("run.scalars");
    v.at(0) = 7;
    f.PutDoubles("run.scalars", v);
  });
  ExpectRefused("run.scalars", [](auto& f) { ToPositionalScalars(f, 11); });  // too few values
  ExpectRefused("run.ts", [&](auto& f) {
    auto v = f.Doubles("run.ts");
    v.at(1) = nan;
    f.PutDoubles("run.ts", v);
  });
  ExpectRefused("run.v_out", [](auto& f) {
    auto v = f.Doubles("run.v_out");
    v.pop_back();
    f.PutDoubles("run.v_out", v);
  });
  ExpectRefused("run.profile_sum",
                [](auto& f) { f.PutDoubles("run.profile_sum", std::vector<double>{1.0}); });
  ExpectRefused("run.crossed",
                [](auto& f) { f.PutU32("run.crossed", std::vector<std::uint32_t>{1000000}); });
  ExpectRefused("run.pvd_files", [](auto& f) { f.PutString("run.pvd_files", "a.vtu\nb.vtu\n"); });
  ExpectRefused("run.no_flow", [](auto& f) {
    f.PutDoubles("run.no_flow", std::vector<double>{2, 0, 0});
  });
  ExpectRefused("dem.particles.id", [](auto& f) {
    auto v = f.U32("dem.particles.id");
    v.at(0) = 1000000;
    f.PutU32("dem.particles.id", v);
  });
  // An older checkpoint (positional scalars, 12 or 14 values) still resumes to the same result:
  // that of the run that never stopped. The fixture's last checkpoint is at the run's end (a
  // resume from it runs no step), so the one resumed here is from mid-run: a watcher asks the run
  // to stop once its first periodic checkpoint exists, and the run stops at its next poll
  // (kStopPollSteps) writing one there. Where the stop is does not matter (a restart is
  // bit-identical anywhere); that it comes before the end does: a run that finished first (a
  // descheduled watcher on a loaded machine) is tried again, three times at most.
  const std::string mid = (std::filesystem::path(*dir_).parent_path() / "stopped").string();
  bool stopped = false;
  for (int attempt = 0; attempt < 3 && !stopped; ++attempt) {
    std::filesystem::remove_all(mid);
    std::atomic<bool> stop{false}, done{false};
    std::thread watcher([&] {
      while (!done.load()) {
        if (std::filesystem::exists(mid + "/checkpoint.bin")) {
          stop.store(true);
          return;
        }
        std::this_thread::sleep_for(std::chrono::microseconds(50));
      }
    });
    RunOptions stopping = OptionsIn(mid);
    stopping.stop_requested = &stop;
    stopped = !RunHopper(*scene_, stopping).completed;
    done.store(true);
    watcher.join();
  }
  ASSERT_TRUE(stopped) << "three runs finished before their stop";
  const CheckpointFile at_stop = CheckpointFile::Read(mid + "/checkpoint.bin");
  const std::size_t rows =
      std::size_t(std::count(uninterrupted_series_->begin(), uninterrupted_series_->end(), '\n'));
  ASSERT_LT(at_stop.Doubles("run.ts").size() + 1, rows) << "the stop came at the run's end";
  // 12 values lack pending_steps (and particle_steps, a cost counter no result here depends on),
  // which then read 0. A stop between polls leaves steps pending (383 here), so the mid-run
  // checkpoint resumes the same only with 14 values; the older 12-value form (from builds that
  // stopped only at whole intervals) is resumed from the fixture's end checkpoint, where none are.
  const bool none_pending = at_stop.Double("run.pending_steps") == 0;
  for (const std::size_t count : {std::size(kScalarNames), std::size_t(12)}) {
    const bool from_mid = count == std::size(kScalarNames) || none_pending;
    const std::string run_dir = from_mid ? mid : *dir_;
    CheckpointFile legacy = from_mid ? at_stop : *good_;
    ToPositionalScalars(legacy, count);
    legacy.Write(run_dir + "/checkpoint.bin");
    ExpectSameResult(RunHopper(*scene_, OptionsIn(run_dir, true)), *uninterrupted_, run_dir,
                     *uninterrupted_series_, std::to_string(count) + " positional scalars");
  }
  // The good checkpoint still resumes, to the same result.
  good_->Write(*dir_ + "/checkpoint.bin");
  ExpectSameResult(RunHopper(*scene_, OptionsIn(*dir_, true)), *uninterrupted_, *dir_,
                   *uninterrupted_series_, "named scalars");
}

// The thread adapter's counts (RunSummary, summary.json) cover every process of a run: a resumed
// run carries the checkpoint's on, and on one thread it adds none, so it ends with exactly the
// checkpoint's. A checkpoint from before the counts resumes with 0.
TEST_F(RunCheckpoint, TheThreadAdaptersCountsCarryAcrossAResume) {
  RunOptions o = OptionsIn((std::filesystem::path(*dir_).parent_path() / "two_threads").string());
  o.threads = 2;
  const RunSummary two = RunHopper(*scene_, o);
  ASSERT_TRUE(two.completed) << two.end_reason;
  // The first probe of one thread comes after 40 steps and lasts at least 5 (thread_adapter.hpp).
  EXPECT_GE(two.one_thread_steps, 5);
  EXPECT_LE(two.one_thread_steps, two.steps);
  const RunRecord record = ReadRunRecordIn(o.out_dir);
  EXPECT_EQ(record.one_thread_steps, two.one_thread_steps);
  EXPECT_EQ(record.thread_switches, two.thread_switches);
  const CheckpointFile saved = CheckpointFile::Read(o.out_dir + "/checkpoint.bin");
  const auto saved_steps = static_cast<std::int64_t>(saved.Double("run.one_thread_steps"));
  EXPECT_GE(saved_steps, 5);
  EXPECT_LE(saved_steps, two.one_thread_steps);
  o.threads = 1;
  o.resume = true;
  const RunSummary resumed = RunHopper(*scene_, o);
  ASSERT_TRUE(resumed.completed) << resumed.end_reason;
  EXPECT_EQ(resumed.one_thread_steps, saved_steps);
  EXPECT_EQ(resumed.thread_switches,
            static_cast<std::int64_t>(saved.Double("run.thread_switches")));
  CheckpointFile older = saved;
  older.Remove("run.one_thread_steps");
  older.Remove("run.thread_switches");
  older.Write(o.out_dir + "/checkpoint.bin");
  const RunSummary from_older = RunHopper(*scene_, o);
  EXPECT_TRUE(from_older.completed);
  EXPECT_EQ(from_older.one_thread_steps, 0);
  EXPECT_EQ(from_older.thread_switches, 0);
}

// A checkpoint holds the run's wall time up to it, and a resumed run (after a stop or a crash)
// adds its own: the fixture's run never stopped, yet its last checkpoint has a wall time.
TEST_F(RunCheckpoint, ACheckpointHoldsTheWallTimeUpToIt) {
  const double saved = good_->Double("run.wall_time_before");
  EXPECT_GT(saved, 0.0);
  good_->Write(*dir_ + "/checkpoint.bin");
  const RunSummary resumed = RunHopper(*scene_, OptionsIn(*dir_, true));
  EXPECT_TRUE(resumed.completed);
  EXPECT_GT(resumed.wall_time_s, saved);
}

TEST_F(RunCheckpoint, ACorruptPackingIsRefused) {
  const std::filesystem::path packings = std::filesystem::path(*dir_).parent_path() / "packings";
  std::filesystem::path packing;
  for (const auto& e : std::filesystem::directory_iterator(packings)) packing = e.path();
  ASSERT_FALSE(packing.empty());
  CheckpointFile f = CheckpointFile::Read(packing.string());
  f.PutDoubles("packing.scalars",
               std::vector<double>{1, std::numeric_limits<double>::quiet_NaN(), 10});
  f.Write(packing.string());
  EXPECT_THROW(
      RunHopper(*scene_,
                OptionsIn((std::filesystem::path(*dir_).parent_path() / "second").string())),
      CheckpointError);
}

}  // namespace
}  // namespace silo::hopper
