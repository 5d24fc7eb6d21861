// SPDX-License-Identifier: MIT
// The command line itself (issue 20): per-command options and help, unknown commands and
// options refused with exit 2 and the nearest name, and every number checked for its form
// before anything runs.
#include "cli_helpers.h"

namespace {

using namespace xplore_cli_test;

bool has(const Result& r, const std::string& text) { return r.output.find(text) != std::string::npos; }

TEST_F(CliRun, an_option_of_another_command_is_refused_before_the_run_starts) {
  // the example: --fps is render's, and `run` once accepted it in silence
  const auto r = run("run " + data("tiny.toml") + output_flag() + " --fps 3");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r, "xplore run: unknown option --fps")) << r.output;
  EXPECT_TRUE(has(r, "xplore run --help")) << r.output;
  EXPECT_FALSE(fs::exists(out)) << "the run started";
}

TEST(CliCommandLine, a_mistyped_option_names_the_nearest_one) {
  const auto r = run("render some_run -o clip.gif --fsp 3");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r, "xplore render: unknown option --fsp (did you mean '--fps'?)")) << r.output;
  const auto joined = run("sweep s.toml --job=2");
  EXPECT_EQ(joined.exit_code, 2) << joined.output;
  EXPECT_TRUE(has(joined, "xplore sweep: unknown option --job (did you mean '--jobs'?)")) << joined.output;
}

TEST(CliCommandLine, a_mistyped_command_names_the_nearest_one) {
  const auto r = run("rnu m.toml");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r, "xplore: unknown command 'rnu' (did you mean 'run'?)")) << r.output;
  const auto far = run("frobnicate");
  EXPECT_EQ(far.exit_code, 2) << far.output;
  EXPECT_TRUE(has(far, "xplore: unknown command 'frobnicate'\n")) << far.output;
  const auto before = run("--plugin-path /tmp run m.toml");
  EXPECT_EQ(before.exit_code, 2) << before.output;
  EXPECT_TRUE(has(before, "xplore: unknown option --plugin-path (a command's options go after it")) << before.output;
}

TEST(CliCommandLine, each_command_has_its_own_help) {
  const auto run_help = run("run --help");
  EXPECT_EQ(run_help.exit_code, 0) << run_help.output;
  EXPECT_TRUE(has(run_help, "Usage: xplore run [OPTIONS] MANIFEST")) << run_help.output;
  EXPECT_TRUE(has(run_help, "--force")) << run_help.output;
  EXPECT_TRUE(has(run_help, "--set SECTION.KEY=VALUE")) << run_help.output;
  EXPECT_FALSE(has(run_help, "--jobs")) << run_help.output;
  const auto sweep_help = run("sweep --help");
  EXPECT_EQ(sweep_help.exit_code, 0) << sweep_help.output;
  EXPECT_TRUE(has(sweep_help, "--jobs")) << sweep_help.output;
  EXPECT_TRUE(has(sweep_help, "--backend")) << sweep_help.output;
  EXPECT_TRUE(has(sweep_help, "status")) << sweep_help.output;
  EXPECT_FALSE(has(sweep_help, "--force")) << sweep_help.output;
  EXPECT_FALSE(has(sweep_help, "run-one")) << "the internal command is shown: " << sweep_help.output;
  const auto overview = run("--help");
  EXPECT_EQ(overview.exit_code, 0) << overview.output;
  for (const char* command : {"run", "resume", "sweep", "plot", "table", "report", "render", "plugins", "check", "new", "version"})
    EXPECT_TRUE(has(overview, std::string("\n  ") + command + " ")) << command << " missing from " << overview.output;
  const auto bare = run("");
  EXPECT_EQ(bare.exit_code, 2) << bare.output;
  EXPECT_TRUE(has(bare, "Usage: xplore")) << bare.output;
}

TEST(CliCommandLine, numbers_are_read_whole_and_in_range) {
  struct Case {
    const char* args;
    const char* message;
  };
  for (const Case& c : {
           Case{"sweep s.toml --jobs 2x", "xplore sweep: --jobs: expects a whole number from 1 up, got '2x'"},
           Case{"sweep s.toml --jobs 0", "xplore sweep: --jobs: expects a whole number from 1 up, got '0'"},
           Case{"sweep s.toml --seeds 1,-2", "xplore sweep: --seeds: expects a whole number from 0 up, got '-2'"},
           Case{"plot r -o f.png --smooth nan", "xplore plot: --smooth: expects a finite number, got 'nan'"},
           Case{"plot r -o f.png --smooth -1", "xplore plot: --smooth: expects a number from 0 to 1000, got '-1'"},
           Case{"table r --milestones 50,1e", "xplore table: --milestones: expects a finite number, got '1e'"},
           Case{"render r -o c.gif --size 10x10", "xplore render: --size: expects WIDTHxHEIGHT between 16 and 4096, got '10x10'"},
           Case{"render r -o c.gif --size 320x240x1", "expects WIDTHxHEIGHT"},
           Case{"render r -o c.gif --fps 1000", "xplore render: --fps: expects a whole number from 1 to 240, got '1000'"},
           Case{"render r -o c.gif --episodes 1.5", "xplore render: --episodes: expects a whole number from 1 up, got '1.5'"},
           Case{"sweep s.toml --backend pbs", "xplore sweep: --backend"},
       }) {
    const auto r = run(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << ":\n" << r.output;
    EXPECT_TRUE(has(r, c.message)) << c.args << ":\n" << r.output;
  }
}

TEST(CliCommandLine, a_missing_argument_names_it) {
  const auto r = run("plot some_runs");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(has(r, "xplore plot: -o is required")) << r.output;
  const auto sweep = run("sweep");
  EXPECT_EQ(sweep.exit_code, 2) << sweep.output;
  EXPECT_TRUE(has(sweep, "xplore sweep: SWEEP is required")) << sweep.output;
  const auto extra = run("resume a b");
  EXPECT_EQ(extra.exit_code, 2) << extra.output;
  EXPECT_TRUE(has(extra, "xplore resume: unexpected argument 'b'")) << extra.output;
}

TEST(CliCommandLine, check_passes_googletest_flags_through_and_refuses_others) {
  const auto listed = run("check classic/Pendulum-v1 --gtest_list_tests");
  EXPECT_EQ(listed.exit_code, 0) << listed.output;
  EXPECT_TRUE(has(listed, "spaces_well_formed")) << listed.output;
  const auto typo = run("check classic/Pendulum-v1 --gtets_filter=x");
  EXPECT_EQ(typo.exit_code, 2) << typo.output;
  EXPECT_TRUE(has(typo, "xplore check: unknown option --gtets_filter")) << typo.output;
}

TEST_F(CliRun, set_takes_its_value_joined_or_apart) {
  const auto r = run("run " + data("tiny.toml") + " --set=run.output=" + out.string() + " --set trainer.progress=false");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(out / "tiny" / "seed3" / "metrics.csv")) << r.output;
}

}  // namespace
