// The run record (hopper/run_record.hpp): summary.json round-trips, older files without a
// version are read, and a bad file is refused naming the file, the key and the rule.
#include "silo/hopper/run_record.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "silo/core/error.hpp"

namespace silo::hopper {
namespace {

RunRecord Example() {
  RunRecord r;
  r.scene = "small";
  r.scene_file = "studies/scenes/small_free_flowing.toml";
  r.scene_echo = "name = \"small\"\n";
  r.completed = true;
  r.end_reason = "empty";
  r.mass_flow_steady = 0.0123;
  r.v_outlet_steady = 0.31;
  r.outlet_porosity = 0.47;
  r.t76_measured = 0.021;
  r.stationary_found = true;
  r.stationary_start = 0.05;
  r.stationary_end = 0.2;
  r.particles = 1500;
  r.steps = 40000;
  r.particle_steps = 5.5e7;
  r.wall_time_s = 12.5;
  r.particle_steps_per_second = 4.4e6;
  r.threads = 2;
  r.thread_switches = 3;
  r.one_thread_steps = 1200;
  r.initial_mass = 0.0016;
  r.discharged_mass = 0.0015;
  r.derived_json = R"({"time_step":2e-6})";
  return r;
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseRunRecord(text, "run/summary.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(RunRecord, RoundTripsThroughSummaryJson) {
  const RunRecord a = Example();
  const RunRecord b = ParseRunRecord(RunRecordJson(a), "x");
  EXPECT_EQ(b.version, RunRecord::kVersion);
  EXPECT_EQ(b.engine, "silo");
  EXPECT_EQ(b.scene, a.scene);
  EXPECT_EQ(b.scene_echo, a.scene_echo);
  EXPECT_DOUBLE_EQ(b.mass_flow_steady, a.mass_flow_steady);
  EXPECT_TRUE(b.stationary_found);
  EXPECT_DOUBLE_EQ(b.stationary_end, 0.2);
  EXPECT_EQ(b.particles, 1500u);
  EXPECT_DOUBLE_EQ(b.Work(), 5.5e7);
  EXPECT_EQ(b.threads, 2);
  EXPECT_EQ(b.thread_switches, 3);
  EXPECT_EQ(b.one_thread_steps, 1200);
  EXPECT_FALSE(b.arched_at.has_value());
  EXPECT_EQ(nlohmann::json::parse(b.derived_json).at("time_step").get<double>(), 2e-6);
  EXPECT_EQ(RunRecordJson(b), RunRecordJson(a));  // the same text again
}

TEST(RunRecord, OlderSummariesWithoutVersionAreRead) {
  nlohmann::json j = nlohmann::json::parse(RunRecordJson(Example()));
  j.erase("version");
  j.erase("engine");
  j.erase("particle_steps");   // absent before the runs counted their work
  j.erase("thread_switches");  // absent before version 2
  j.erase("one_thread_steps");
  const RunRecord r = ParseRunRecord(j.dump(), "old/summary.json");
  EXPECT_EQ(r.version, 0);
  EXPECT_EQ(r.engine, "silo");
  EXPECT_DOUBLE_EQ(r.Work(), 1500.0 * 40000.0);  // particles x steps
  EXPECT_EQ(r.one_thread_steps, 0);
}

TEST(RunRecord, BadFilesNameTheFileTheKeyAndTheRule) {
  nlohmann::json j = nlohmann::json::parse(RunRecordJson(Example()));
  auto with = [&](const std::string& key, const nlohmann::json& value) {
    nlohmann::json k = j;
    k[key] = value;
    return ErrorOf(k.dump());
  };
  auto without = [&](const std::string& key) {
    nlohmann::json k = j;
    k.erase(key);
    return ErrorOf(k.dump());
  };
  const std::string unknown = with("mass_flow_stedy", 0.1);
  EXPECT_NE(unknown.find("run/summary.json"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("mass_flow_stedy"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("unknown key"), std::string::npos) << unknown;
  EXPECT_NE(without("arched").find("'arched'"), std::string::npos);
  EXPECT_NE(without("arched").find("missing"), std::string::npos);
  EXPECT_NE(with("particles", "many").find("wrong type"), std::string::npos);
  EXPECT_NE(with("version", 99).find("newer silo"), std::string::npos);
  EXPECT_NE(with("stationary_window", 3).find("stationary_window"), std::string::npos);
  EXPECT_NE(ErrorOf("{not json").find("not valid JSON"), std::string::npos);
  EXPECT_NE(ErrorOf("[1, 2]").find("not a JSON object"), std::string::npos);
}

}  // namespace
}  // namespace silo::hopper
