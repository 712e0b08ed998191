// A sweep's tasks are independent: run one by one in any order (flow tasks before the settle
// tasks they would have used, one of them twice), they reduce to exactly what the local sweep
// writes; a finished task is recognised and left out of the Slurm arrays.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include "src/sim/member_run.h"
#include "src/sim/scenario.h"
#include "src/cluster/slurm.h"
#include "src/cluster/sweep_tasks.h"
#include "tests/helpers.h"

TEST_SUITE_BEGIN("fast");  // ctest -L fast; the slow cases say so (doctest::test_suite("slow"))

using namespace silo;
namespace fs = std::filesystem;

namespace {

// A sweep of 2 configurations x 2 members of a tiny silo, in a scratch folder of its own.
Sweep tiny_sweep(const std::string& name) {
  const std::string dir = test::scratch_path(name);
  fs::create_directories(dir);
  std::ofstream(dir + "/base.json") << R"({"silo": {"width": 12, "outlet": {"width": 4}}, "grains": {"count": 120},
      "filling": {"max_settle_time": 0.5}, "time": {"transient": 0.2, "duration": 0.5, "sample_every": 50},
      "ensemble": {"members": 2}})";
  std::ofstream(dir + "/tiny.sweep.json") << R"({"name": "tiny", "base": "base.json", "outlet_widths": [3, 4], "e": [0]})";
  return load_sweep(dir + "/tiny.sweep.json");
}

std::string text_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

}  // namespace

TEST_CASE("a_sweep_lists_its_settle_tasks_first_then_configuration_by_member") {
  const Sweep sw = tiny_sweep("order");
  const auto tasks = sweep_tasks(sw);
  REQUIRE(tasks.size() == 6);
  CHECK(tasks[0].kind == SweepTask::Kind::Settle);
  CHECK(tasks[1].kind == SweepTask::Kind::Settle);
  CHECK(tasks[1].member == 1);
  CHECK(tasks[2].describe(sw) == "D3_e0 member 0");
  CHECK(tasks[5].describe(sw) == "D4_e0 member 1");
  CHECK(tasks[0].particle_steps == doctest::Approx(0.5 / 1e-4 * 120));
  CHECK(tasks[2].particle_steps == doctest::Approx(0.7 / 1e-4 * 120));
}

TEST_CASE("tasks_run_in_any_order_reduce_to_the_local_sweep_results_bit_for_bit") {
  const Sweep sw = tiny_sweep("any_order");
  const std::string local = test::scratch_path("any_order/local"), tasks_out = test::scratch_path("any_order/tasks");
  claim_sweep_folder(sw, local);
  const LocalSweep l = run_sweep_locally(sw, local, 2, TaskControl{}, false);
  CHECK(l.complete);
  CHECK(l.ran == 6);
  reduce_sweep(sw, local);

  claim_sweep_folder(sw, tasks_out);
  const auto tasks = sweep_tasks(sw);
  // Flow tasks first (each settles its member itself), then the settle tasks (already done).
  for (int i : {5, 2, 4, 3}) CHECK(run_sweep_task(sw, tasks_out, tasks[static_cast<std::size_t>(i)], {}) == TaskOutcome::Done);
  CHECK(run_sweep_task(sw, tasks_out, tasks[2], {}) == TaskOutcome::AlreadyDone);
  CHECK(run_sweep_task(sw, tasks_out, tasks[0], {}) == TaskOutcome::AlreadyDone);
  const auto report = reduce_sweep(sw, tasks_out);
  for (const auto& r : report) {
    CHECK(r.written);
    CHECK(r.missing.empty());
    CHECK(text_of(tasks_out + "/" + r.folder + "/profile.csv") == text_of(local + "/" + r.folder + "/profile.csv"));
    CHECK(text_of(tasks_out + "/" + r.folder + "/field.csv") == text_of(local + "/" + r.folder + "/field.csv"));
  }
}

TEST_CASE("a_stopped_task_continues_from_its_checkpoint_to_the_uninterrupted_result") {
  const Sweep sw = tiny_sweep("stopped");
  const std::string a = test::scratch_path("stopped/a"), b = test::scratch_path("stopped/b");
  const auto tasks = sweep_tasks(sw);
  std::atomic<bool> stop{true};  // stops at the first chunk boundary, after a checkpoint
  TaskControl stopping;
  stopping.stop = &stop;
  CHECK(run_sweep_task(sw, a, tasks[3], stopping) == TaskOutcome::Stopped);
  CHECK(fs::exists(a + "/D3_e0/checkpoints/member_0001.ckpt"));
  CHECK(task_checkpoint_status(sw, a, tasks[3]) == "checkpointed before the outlet opened");  // silo sweep --plan
  CHECK(task_checkpoint_status(sw, a, tasks[2]).empty());
  CHECK(run_sweep_task(sw, a, tasks[3], {}) == TaskOutcome::Continued);
  CHECK(run_sweep_task(sw, b, tasks[3], {}) == TaskOutcome::Done);
  CHECK(!fs::exists(a + "/D3_e0/checkpoints/member_0001.ckpt"));
  reduce_sweep(sw, a), reduce_sweep(sw, b);
  CHECK(text_of(a + "/D3_e0/profile.csv") == text_of(b + "/D3_e0/profile.csv"));
}

TEST_CASE("a_partial_sweep_reduces_what_finished_and_names_the_missing_members") {
  const Sweep sw = tiny_sweep("partial");
  const std::string out = test::scratch_path("partial/out");
  const auto tasks = sweep_tasks(sw);
  run_sweep_task(sw, out, tasks[2], {});  // D3_e0 member 0 only
  const auto report = reduce_sweep(sw, out);
  REQUIRE(report.size() == 2);
  CHECK(report[0].written);
  CHECK(report[0].missing == std::vector<int>{1});
  CHECK_FALSE(report[1].written);
  CHECK(report[1].missing == std::vector<int>{0, 1});
  CHECK(text_of(out + "/D3_e0/summary.json").find("\"complete\": false") != std::string::npos);

  // Slurm arrays hold only what is unfinished: settle member 0 is done too (task 2 settled it).
  Calibration speed{1e7, "given"};
  SlurmOptions o;
  o.silo = "/usr/bin/silo";
  const SlurmPlan p = write_slurm_jobs(sw, out, tasks, speed, o);
  CHECK(p.settle_tasks == 1);
  CHECK(p.flow_tasks == 3);
  CHECK(text_of(out + "/slurm/settle.sbatch").find("#SBATCH --array=1%100") != std::string::npos);
  CHECK(text_of(out + "/slurm/flow.sbatch").find("#SBATCH --array=3-5%100") != std::string::npos);
  // The flow limit: 2 x 0.7/1e-4 x 120 particle-steps at 1e7 per second, + 5 minutes.
  CHECK(p.flow_limit_s == 301);
}

TEST_CASE("another_sweep_in_the_same_folder_is_refused") {
  const Sweep sw = tiny_sweep("claim");
  const std::string out = test::scratch_path("claim/out");
  claim_sweep_folder(sw, out);
  Sweep other = sw;
  other.sets.push_back("contact.friction=0.2");
  CHECK_THROWS_WITH_AS(claim_sweep_folder(other, out), doctest::Contains("holds another sweep (set differs)"), ScenarioError);
}

TEST_CASE("a_sweep_may_gain_configurations_and_drop_those_that_never_ran") {
  const Sweep sw = tiny_sweep("grow");
  const std::string dir = test::scratch_path("grow"), out = dir + "/out";
  claim_sweep_folder(sw, out);
  const auto sweep_with = [&](const std::string& groups) {
    std::ofstream(dir + "/tiny.sweep.json") << R"({"name": "tiny", "base": "base.json", "groups": [)" + groups + "]}";
    return load_sweep(dir + "/tiny.sweep.json");
  };
  const auto recorded = [&] {
    const auto record = nlohmann::json::parse(text_of(out + "/sweep.json"));
    std::vector<std::string> folders;
    for (const auto& c : record["configurations"]) folders.push_back(c["folder"]);
    return folders;
  };
  claim_sweep_folder(sweep_with(R"({"outlet_widths": [3, 4, 5], "e": [0]})"), out);
  CHECK(recorded() == std::vector<std::string>{"D3_e0", "D4_e0", "D5_e0"});
  claim_sweep_folder(sweep_with(R"({"outlet_widths": [3, 5], "e": [0]})"), out);  // D4 never ran
  CHECK(recorded() == std::vector<std::string>{"D3_e0", "D5_e0"});
  fs::create_directories(out + "/D3_e0/members");
  CHECK_THROWS_WITH_AS(claim_sweep_folder(sweep_with(R"({"outlet_widths": [5], "e": [0]})"), out),
                       doctest::Contains("configuration D3_e0 is gone from the sweep file but its folder holds results"), ScenarioError);
  CHECK_THROWS_WITH_AS(claim_sweep_folder(sweep_with(R"({"outlet_widths": [3, 5], "e": [0], "set": ["contact.friction=0.2"]})"), out),
                       doctest::Contains("configuration D3_e0 differs"), ScenarioError);
  CHECK(recorded() == std::vector<std::string>{"D3_e0", "D5_e0"});  // a refusal leaves the record
}

TEST_CASE("a_reduction_that_finds_nothing_new_leaves_the_files_as_they_are") {
  const Sweep sw = tiny_sweep("unchanged");
  const std::string out = test::scratch_path("unchanged/out");
  claim_sweep_folder(sw, out);
  REQUIRE(run_sweep_locally(sw, out, 2, TaskControl{}, false).complete);
  reduce_sweep(sw, out);
  // Written by another commit of the program, the same numbers: a committed study's files stay.
  const std::string summary = out + "/D3_e0/summary.json", record = out + "/D3_e0/run.json";
  for (const std::string& path : {summary, record}) {
    nlohmann::json j = nlohmann::json::parse(text_of(path));
    j["git"] = "0000000";
    std::ofstream(path) << j.dump(2) << "\n";
  }
  reduce_sweep(sw, out);
  CHECK(nlohmann::json::parse(text_of(summary))["git"] == "0000000");
  CHECK(nlohmann::json::parse(text_of(record))["git"] == "0000000");
  // A member gone: the summary says so, written anew.
  fs::remove(out + "/D3_e0/members/member_0001.json");
  reduce_sweep(sw, out);
  CHECK(nlohmann::json::parse(text_of(summary))["git"] != "0000000");
  CHECK(nlohmann::json::parse(text_of(summary))["complete"] == false);
}

TEST_CASE("slurm_array_and_time_formats") {
  CHECK(array_spec({0, 1, 2, 5, 7, 8}) == "0-2,5,7-8");
  CHECK(array_spec({4}) == "4");
  CHECK(slurm_time(3725) == "0-01:02:05");
  CHECK(slurm_time(2 * 86400 + 61) == "2-00:01:01");
  CHECK(slurm_time(5) == "0-00:01:00");  // Slurm's resolution is a minute
}

TEST_CASE("the_speed_calibration_times_a_settled_flowing_silo_not_a_fresh_filling") {
  // The time limits of a cluster sweep come from this speed. A fresh filling has almost no
  // contacts, and the force loop runs it 2.6x faster than a flowing silo (the paper silo).
  const std::string dir = test::scratch_path("calibration");
  fs::create_directories(dir);
  std::ofstream(dir + "/base.json") << R"({"silo": {"width": 20, "outlet": {"width": 6}}, "grains": {"count": 600},
      "filling": {"max_settle_time": 8}})";
  std::ofstream(dir + "/cal.sweep.json") << R"({"name": "cal", "base": "base.json", "outlet_widths": [6], "e": [0]})";
  const Sweep sw = load_sweep(dir + "/cal.sweep.json");
  const Calibration cal = calibrate_speed(sw, 0.3);
  SiloSetup fresh = make_silo(parse_scenario(sw.configs.at(0).scenario_text, sw.base_file, sw.sets), "native", 1);
  fresh.backend->advance(1000);
  const double fresh_contacts = static_cast<double>(fresh.backend->contact_count()) / 600;
  MESSAGE(cal.how << "; a fresh filling: " << fresh_contacts << " contacts per grain");
  CHECK(cal.particle_steps_per_second > 0);
  CHECK(cal.contacts_per_grain > 0.3);
  CHECK(cal.contacts_per_grain > 5 * fresh_contacts);
  // The contacts are of the state the timing starts from, not of however far a loaded machine
  // got in the budget (this test once failed under load when they were counted at the end).
  const Calibration brief = calibrate_speed(sw, 0.01);
  CHECK(brief.contacts_per_grain == cal.contacts_per_grain);
}

TEST_CASE("a_sweep_group_adds_its_own_overrides_after_the_sweeps") {
  const std::string dir = test::scratch_path("groups");
  fs::create_directories(dir);
  std::ofstream(dir + "/base.json") << R"({"silo": {"width": 12, "outlet": {"width": 4}}, "grains": {"count": 120}})";
  std::ofstream(dir + "/g.sweep.json") << R"({"name": "g", "base": "base.json", "set": ["sampling.field_top=0", "ensemble.members=1"],
    "groups": [{"outlet_widths": [3], "s": [0], "set": ["sampling.field_top=5"]}, {"outlet_widths": [4], "e": [0]}]})";
  const Sweep sw = load_sweep(dir + "/g.sweep.json");
  REQUIRE(sw.configs.size() == 2);
  CHECK(sw.configs[0].sets == std::vector<std::string>{"sampling.field_top=0", "ensemble.members=1", "sampling.field_top=5"});
  CHECK(sw.configs[1].sets == std::vector<std::string>{"sampling.field_top=0", "ensemble.members=1"});
  // The settled silo does not depend on the fields: both groups share each member's filling.
  const auto tasks = sweep_tasks(sw);
  CHECK(std::count_if(tasks.begin(), tasks.end(), [](const SweepTask& t) { return t.kind == SweepTask::Kind::Settle; }) == 1);
  std::ofstream(dir + "/bad.sweep.json") << R"({"name": "b", "base": "base.json", "groups": [{"outlet_widths": [3], "s": [0], "set": "x=1"}]})";
  CHECK_THROWS_WITH_AS(load_sweep(dir + "/bad.sweep.json"), doctest::Contains("groups[0]: key 'set' must be an array"), ScenarioError);
}

TEST_CASE("groups_that_differ_in_their_overrides_alone_are_told_apart_by_their_label") {
  const std::string dir = test::scratch_path("labels");
  fs::create_directories(dir);
  std::ofstream(dir + "/base.json") << R"({"silo": {"width": 12, "outlet": {"width": 4}}, "grains": {"count": 120}})";
  std::ofstream(dir + "/l.sweep.json") << R"({"name": "l", "base": "base.json", "groups": [
    {"outlet_widths": [4], "e": [0], "set": ["silo.obstacles=[{\"x\": 0, \"y\": 4, \"diameter\": 2}]"], "label": "obstacle4"},
    {"outlet_widths": [4], "e": [0], "set": ["silo.obstacles=[{\"x\": 0, \"y\": 6, \"diameter\": 2}]"], "label": "obstacle6"},
    {"outlet_widths": [4], "e": [0]}]})";
  const Sweep sw = load_sweep(dir + "/l.sweep.json");
  REQUIRE(sw.configs.size() == 3);
  CHECK(sw.configs[0].folder == "D4_e0_obstacle4");
  CHECK(sw.configs[1].folder == "D4_e0_obstacle6");
  CHECK(sw.configs[2].folder == "D4_e0");
  std::ofstream(dir + "/bad.sweep.json") << R"({"name": "b", "base": "base.json", "groups": [{"outlet_widths": [3], "s": [0], "label": "a/b"}]})";
  CHECK_THROWS_WITH_AS(load_sweep(dir + "/bad.sweep.json"), doctest::Contains("groups[0]: key 'label' must be a plain name"), ScenarioError);
}

TEST_CASE("a_sweep_runs_an_identical_scenario_once_and_shows_it_under_both_names") {
  // In a silo 12 wide an outlet 4 wide at e = 4 is the outlet at s = 0: one scenario, two names.
  const std::string dir = test::scratch_path("same");
  fs::create_directories(dir);
  std::ofstream(dir + "/base.json") << R"({"silo": {"width": 12, "outlet": {"width": 4}}, "grains": {"count": 120},
      "filling": {"max_settle_time": 0.5}, "time": {"transient": 0.2, "duration": 0.5, "sample_every": 50},
      "ensemble": {"members": 2}})";
  std::ofstream(dir + "/same.sweep.json") << R"({"name": "same", "base": "base.json",
      "groups": [{"outlet_widths": [4], "e": [4, 0]}, {"outlet_widths": [4], "s": [0]}]})";
  const Sweep sw = load_sweep(dir + "/same.sweep.json");
  REQUIRE(sw.configs.size() == 3);
  CHECK(sw.configs[2].folder == "D4_s0");
  CHECK(sw.configs[2].same_as == 0);  // D4_e4
  CHECK(sw.configs[1].same_as == -1);
  CHECK(sw.to_json()["same_scenario"]["D4_s0"] == "D4_e4");
  const auto tasks = sweep_tasks(sw);
  CHECK(tasks.size() == 2 + 4);  // 2 settle, and flow for D4_e4 and D4_e0 only
  for (const auto& t : tasks) CHECK(t.describe(sw).find("D4_s0") == std::string::npos);
  const std::string out = dir + "/out";
  claim_sweep_folder(sw, out);
  const LocalSweep l = run_sweep_locally(sw, out, 2, TaskControl{}, false);
  CHECK(l.complete);
  CHECK(l.ran == 6);
  for (const auto& r : reduce_sweep(sw, out)) {
    CHECK(r.written);
    CHECK(r.missing.empty());
  }
  CHECK_FALSE(fs::exists(out + "/D4_s0/members"));
  CHECK(text_of(out + "/D4_s0/profile.csv") == text_of(out + "/D4_e4/profile.csv"));
  CHECK(text_of(out + "/D4_s0/summary.json").find("\"same_scenario_as\": \"D4_e4\"") != std::string::npos);
  // Rerun, the folder is the same sweep (its record is unchanged) and nothing is left to do.
  claim_sweep_folder(load_sweep(dir + "/same.sweep.json"), out);
  CHECK(run_sweep_locally(sw, out, 2, TaskControl{}, false).already_done == 6);
  // Without its settled silos (a shipped sweep does not ship them), nothing is settled again:
  // every member they would serve is done; an interrupted rerun still counts what is done.
  fs::remove_all(out + "/settled");
  for (const auto& t : tasks) CHECK_FALSE(task_needed(sw, out, t));
  const LocalSweep again = run_sweep_locally(sw, out, 2, TaskControl{}, false);
  CHECK(again.ran == 0);
  CHECK(again.already_done == 6);
  CHECK((!fs::exists(out + "/settled") || fs::is_empty(out + "/settled")));
  std::atomic<bool> stop{true};
  TaskControl stopped;
  stopped.stop = &stop;
  CHECK(run_sweep_locally(sw, out, 2, stopped, false).already_done == 6);
}

TEST_SUITE_END();
