// SPDX-License-Identifier: MIT
// End-to-end tests of the xplore command through a real process and real files.
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli_helpers.h"

namespace {

using namespace xplore_cli_test;

TEST_F(CliRun, tiny_run_writes_metrics_and_the_resolved_manifest) {
  const auto r = run("run " + data("tiny.toml") + output_flag() + " --set learner.lr=5e-4");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const fs::path dir = out / "tiny" / "seed3";
  const auto metrics = read(dir / "metrics.csv");
  std::istringstream lines(metrics);
  std::string header, row1, row2, extra;
  std::getline(lines, header);
  std::getline(lines, row1);
  std::getline(lines, row2);
  EXPECT_FALSE(std::getline(lines, extra)) << "expected one row per evaluation (2)";
  EXPECT_EQ(header.rfind("step,env_steps,episodes,env_episodes,wall_time_s,steps_per_s,train_return,eval_return", 0), 0u) << header;
  EXPECT_EQ(row1.rfind("150,150,", 0), 0u) << row1;
  EXPECT_EQ(row2.rfind("300,300,", 0), 0u) << row2;

  // the resolved manifest has every parameter, defaults included, and the override
  const auto resolved = read(dir / "manifest.resolved.toml");
  EXPECT_NE(resolved.find("lr = 0.0005"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("policy_delay = 2"), std::string::npos) << "a default is missing";
  EXPECT_NE(resolved.find("id = \"classic/Pendulum-v1\""), std::string::npos);
  EXPECT_NE(read(dir / "log.txt").find("eval  step 300"), std::string::npos);
}

// The env's episode measures become columns: env/NAME with one actor, env/ACTOR/NAME with
// QXplore's two (named by the explorer), eval_NAME and POLICY/eval_NAME for evaluations;
// MountainCar's x_max lies on its track and at or past the start of every episode
TEST_F(CliRun, episode_measures_become_columns_named_by_actor_and_policy) {
  const std::string car = " --set env.id=classic/MountainCarContinuous-v0 --set env.max_episode_steps=50";
  const auto header_and_first_row = [&](const std::string& name, const std::string& flags) {
    const auto r = run("run " + data("tiny.toml") + output_flag() + car + " --set run.name=" + name + flags);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    std::istringstream lines(read(out / name / "seed3" / "metrics.csv"));
    std::string header, row;
    std::getline(lines, header);
    std::getline(lines, row);
    std::vector<std::string> names, values;
    for (std::istringstream h(header); std::getline(h, names.emplace_back(), ',');) {}
    for (std::istringstream v(row); std::getline(v, values.emplace_back(), ',');) {}
    std::map<std::string, std::string> cells;
    for (std::size_t i = 0; i < names.size() && i < values.size(); ++i) cells[names[i]] = values[i];
    return cells;
  };
  const auto in_track = [](const std::string& cell) {
    if (cell.empty()) return false;
    const double x = std::stod(cell);
    return x >= -0.6 && x <= 0.6;  // starts in [-0.6, -0.4), the track ends at 0.6
  };
  const auto one = header_and_first_row("one", "");
  for (const char* column : {"env/x_max", "eval_x_max"}) {
    ASSERT_TRUE(one.count(column)) << column;
    EXPECT_TRUE(in_track(one.at(column))) << column << " = " << one.at(column);
  }
  const auto two = header_and_first_row("two", " --set 'explorer={id=\"qxplore-v1\"}'");
  for (const char* column : {"env/q_actor/x_max", "env/qx_actor/x_max", "eval_x_max", "qx/eval_x_max"}) {
    ASSERT_TRUE(two.count(column)) << column;
    EXPECT_TRUE(in_track(two.at(column))) << column << " = " << two.at(column);
  }
  EXPECT_FALSE(two.count("env/x_max"));
}

TEST_F(CliRun, run_folder_records_the_path_and_sha256_of_every_plugin) {
  const auto r = run("run " + data("tiny.toml") + output_flag());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto record = read(out / "tiny" / "seed3" / "plugins.txt");
  std::istringstream lines(record);
  int plugins = 0;
  bool classic = false;
  for (std::string digest, path, name; lines >> digest >> path >> name; ++plugins) {
    std::string version;
    lines >> version;
    EXPECT_EQ(digest.size(), 64u) << record;
    EXPECT_EQ(digest.find_first_not_of("0123456789abcdef"), std::string::npos) << record;
    EXPECT_TRUE(fs::exists(path)) << path;
    if (name == "classic") classic = true;
  }
  EXPECT_GE(plugins, 4) << record;
  EXPECT_TRUE(classic) << record;
}

TEST_F(CliRun, resolved_manifest_reruns_to_the_same_metrics) {
  ASSERT_EQ(run("run " + data("tiny.toml") + output_flag() + " --set trainer.progress=false").exit_code, 0);
  const fs::path dir = out / "tiny" / "seed3";
  const fs::path copy = out / "rerun.toml";
  fs::copy_file(dir / "manifest.resolved.toml", copy);
  const auto r = run("run " + copy.string() + " --set run.name=again");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // identical numbers except the wall-clock columns
  auto strip_time = [](const std::string& csv) {
    std::istringstream in(csv);
    std::string line, result;
    while (std::getline(in, line)) {
      std::istringstream cells(line);
      std::string cell;
      int col = 0;
      while (std::getline(cells, cell, ',')) {
        if (col != 4 && col != 5) result += cell + ",";
        ++col;
      }
      result += "\n";
    }
    return result;
  };
  EXPECT_EQ(strip_time(read(dir / "metrics.csv")), strip_time(read(out / "again" / "seed3" / "metrics.csv")));
}

TEST_F(CliRun, plugins_are_found_through_the_manifest_plugin_paths) {
  const std::string set_paths = std::string(" --set 'run.plugin_paths=[\"") + XPLORE_FIXTURE_DIR + "\"]'";
  const auto r = run("run " + data("tiny.toml") + output_flag() + set_paths + " --set env.id=fixture/Counter-v0");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("fixture/Counter-v0 with td3_cem-v1"), std::string::npos) << r.output;
  const auto without = run("run " + data("tiny.toml") + output_flag() + " --set env.id=fixture/Counter-v0");
  EXPECT_EQ(without.exit_code, 2);
  EXPECT_NE(without.output.find("unknown env id 'fixture/Counter-v0'"), std::string::npos) << without.output;
}

TEST_F(CliRun, existing_run_folder_is_not_overwritten_without_force) {
  ASSERT_EQ(run("run " + data("tiny.toml") + output_flag()).exit_code, 0);
  const auto again = run("run " + data("tiny.toml") + output_flag());
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_NE(again.output.find("already holds a run"), std::string::npos) << again.output;
  EXPECT_EQ(run("run " + data("tiny.toml") + output_flag() + " --force").exit_code, 0);
}

struct BadManifest {
  const char* file;
  const char* location;  // file:line:column (or file) the error must name
  const char* message;   // what the error must say
};

void PrintTo(const BadManifest& c, std::ostream* os) { *os << c.file; }

class CliBadManifest : public CliRun, public ::testing::WithParamInterface<BadManifest> {};

TEST_P(CliBadManifest, gives_one_clear_error_exit_2_and_no_run_folder) {
  const auto& c = GetParam();
  const auto r = run("run " + data(c.file) + output_flag());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(c.location), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(c.message), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out)) << "a run folder was created for a bad manifest";
}

INSTANTIATE_TEST_SUITE_P(
    Corpus, CliBadManifest,
    ::testing::Values(
        BadManifest{"unknown_key.toml", "unknown_key.toml:5:1", "unknown key 'lrr' in [learner] (td3_cem-v1) (did you mean 'lr'?)"},
        BadManifest{"unknown_id.toml", "unknown_id.toml:4:1", "unknown explorer id 'epsilon_greedy-v2' (did you mean 'epsilon_greedy-v1'?)"},
        BadManifest{"out_of_range.toml", "out_of_range.toml:5:1", "'gamma' = 1.5 is out of range; expected a value in [0, 1]"},
        BadManifest{"wrong_type.toml", "wrong_type.toml:4:1", "'batch_size' expects a integer, found a string"},
        BadManifest{"syntax_error.toml", "syntax_error.toml:2:", "TOML syntax error"},
        BadManifest{"cycle_a.toml", "cycle_a.toml", "include cycle"},
        BadManifest{"no_such_file.toml", "no_such_file.toml", "manifest not found"}),
    [](const auto& info) {
      std::string s = info.param.file;
      return s.substr(0, s.find('.'));
    });

TEST_F(CliRun, replay_that_cannot_fit_in_memory_is_refused_at_start) {
  const auto r = run("run " + data("tiny.toml") + output_flag() + " --set trainer.replay_capacity=9000000000");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--set trainer.replay_capacity=9000000000: replay memory of"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("does not fit"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(CliRun, bad_override_names_the_override) {
  const auto r = run("run " + data("tiny.toml") + output_flag() + " --set learner.gama=0.9");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--set learner.gama=0.9: unknown key 'gama'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("did you mean 'gamma'?"), std::string::npos) << r.output;
}

TEST_F(CliRun, plot_and_table_aggregate_real_runs_over_seeds) {
  // two methods x two seeds of a short real run
  for (const char* method : {"epsilon_greedy-v1", "rnd-v1"})
    for (int seed : {1, 2})
      ASSERT_EQ(run("run " + data("tiny.toml") + output_flag() + " --set run.name=" + method + " --set explorer.id=" +
                    method + " --set run.seed=" + std::to_string(seed) + " --set trainer.total_steps=600 --set trainer.eval_every=200")
                    .exit_code,
                0);
  const auto r = run("plot " + out.string() + " -o " + (out / "fig.png").string() + " --smooth 0");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("4 runs, 2 curves"), std::string::npos) << r.output;
  const auto png = read(out / "fig.png");
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(1, 3), "PNG");

  // the aggregated CSV holds the mean over both seeds of each eval row
  auto eval_at = [&](const std::string& method, int seed, int step) {
    std::istringstream csv(read(out / method / ("seed" + std::to_string(seed)) / "metrics.csv"));
    std::string line, cell;
    std::getline(csv, line);
    int column = 0;  // eval_return's, found by name
    for (std::istringstream header(line); std::getline(header, cell, ',') && cell != "eval_return";) ++column;
    while (std::getline(csv, line))
      if (std::stoi(line) == step) {
        std::istringstream cells(line);
        for (int i = 0; i <= column; ++i) std::getline(cells, cell, ',');
        return std::stod(cell);
      }
    return std::nan("");
  };
  const double expected = 0.5 * (eval_at("rnd-v1", 1, 400) + eval_at("rnd-v1", 2, 400));
  std::istringstream agg(read(out / "fig.csv"));
  std::string line;
  bool found = false;
  while (std::getline(agg, line))
    if (line.rfind("classic/Pendulum-v1,rnd-v1,400,", 0) == 0) {
      const double mean = std::stod(line.substr(std::string("classic/Pendulum-v1,rnd-v1,400,").size()));
      EXPECT_NEAR(mean, expected, 1e-4 * std::abs(expected)) << line;
      EXPECT_EQ(line.substr(line.rfind(',') + 1), "2") << "two seeds at this point";
      found = true;
    }
  EXPECT_TRUE(found) << read(out / "fig.csv");

  EXPECT_EQ(run("plot " + out.string() + " -o " + (out / "fig.svg").string()).exit_code, 0);
  EXPECT_NE(read(out / "fig.svg").find("<svg"), std::string::npos);

  const auto table = run("table " + out.string() + " --milestones -1e9,1e9");
  ASSERT_EQ(table.exit_code, 0) << table.output;
  EXPECT_NE(table.output.find("epsilon_greedy-v1"), std::string::npos) << table.output;
  EXPECT_NE(table.output.find("never"), std::string::npos) << "1e9 is never reached\n" << table.output;
}

TEST(Cli, plugins_lists_components_with_parameters_and_failures) {
  const auto r = run(std::string("plugins --plugin-path ") + XPLORE_FIXTURE_DIR);
  EXPECT_EQ(r.exit_code, 0);
  for (const char* s : {"classic/Pendulum-v1", "classic/MountainCarContinuous-v0", "classic/DeepSea-v0", "td3_cem-v1",
                        "epsilon_greedy-v1", "cem_samples", "= 64", "fixture_wrong_abi.so", "handshake refused"})
    EXPECT_NE(r.output.find(s), std::string::npos) << "missing '" << s << "' in\n" << r.output;
}

TEST(Cli, plugins_are_found_through_XPLORE_PLUGIN_PATH) {
  const auto without = run("plugins");
  EXPECT_EQ(without.output.find("fixture_good"), std::string::npos) << "fixtures must not be on the default path";
  ::setenv("XPLORE_PLUGIN_PATH", (std::string("/nonexistent:") + XPLORE_FIXTURE_DIR).c_str(), 1);
  const auto with = run("plugins");
  ::unsetenv("XPLORE_PLUGIN_PATH");
  EXPECT_NE(with.output.find("plugin fixture_good 1.0.0"), std::string::npos) << with.output;
  EXPECT_NE(with.output.find("classic/Pendulum-v1"), std::string::npos) << "the install folder is still searched";
}

// The verdict `xplore check` printed for one check of one component: the first word of
// its report line ("PASS", "FAIL", "SKIP"), or "" when the report has no such line.
std::string verdict(const std::string& report, const std::string& id, const std::string& test) {
  std::size_t start = 0;
  while (start < report.size()) {
    const std::size_t end = std::min(report.find('\n', start), report.size());
    const std::string line = report.substr(start, end - start);
    const std::size_t word = line.find("  ");
    if (word != std::string::npos && line.compare(word + 2, id.size() + 1, id + " ") == 0 &&
        line.find(" " + test + "/") != std::string::npos)
      return line.substr(0, word);
    start = end + 1;
  }
  return "";
}

TEST(Cli, check_verdicts_are_read_per_line) {
  // the reading itself, on a report of both verdicts: a name found elsewhere in the
  // report (a passing line, a message) is not a verdict
  const std::string report =
      "PASS  a/Env-v0     EnvConformance spaces_well_formed/a_Env_v0_0\n"
      "FAIL  a/Env-v0     EnvConformance step_before_reset_is_an_error/a_Env_v0_0\n"
      "      step_before_reset_is_an_error: expected a throw\n";
  EXPECT_EQ(verdict(report, "a/Env-v0", "spaces_well_formed"), "PASS");
  EXPECT_EQ(verdict(report, "a/Env-v0", "step_before_reset_is_an_error"), "FAIL");
  EXPECT_EQ(verdict(report, "a/Env", "spaces_well_formed"), "");
  EXPECT_EQ(verdict(report, "a/Env-v0", "reset_observation_inside_space"), "");
}

TEST(Cli, check_passes_a_conforming_plugin_file) {
  const auto r = run(std::string("check ") + XPLORE_FIXTURE_DIR + "/fixture_good.so");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  for (const char* test : {"spaces_well_formed", "step_before_reset_is_an_error", "same_seed_gives_same_rollout",
                           "truncates_at_the_limit"})
    EXPECT_EQ(verdict(r.output, "fixture/Counter-v0", test), "PASS") << test << "\n" << r.output;
  EXPECT_NE(r.output.find(" passed, 0 failed"), std::string::npos) << r.output;
}

TEST(Cli, check_fails_a_nonconforming_env_with_a_readable_report) {
  const auto r = run(std::string("check ") + XPLORE_FIXTURE_DIR + "/fixture_nonconforming_env.so");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  // what the fixture breaks fails, each in its own check; what it keeps passes
  EXPECT_EQ(verdict(r.output, "fixture/Leaky-v0", "step_before_reset_is_an_error"), "FAIL") << r.output;
  EXPECT_EQ(verdict(r.output, "fixture/Leaky-v0", "step_observations_inside_space_and_rewards_finite"), "FAIL") << r.output;
  EXPECT_EQ(verdict(r.output, "fixture/Leaky-v0", "truncates_at_the_limit"), "FAIL") << r.output;
  EXPECT_EQ(verdict(r.output, "fixture/Leaky-v0", "spaces_well_formed"), "PASS") << r.output;
  EXPECT_EQ(verdict(r.output, "fixture/Leaky-v0", "reset_observation_inside_space"), "PASS") << r.output;
}

TEST(Cli, check_of_an_unknown_id_suggests_one) {
  const auto r = run("check classic/Pendulum-v2");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("did you mean 'classic/Pendulum-v1'?"), std::string::npos) << r.output;
}

}  // namespace
