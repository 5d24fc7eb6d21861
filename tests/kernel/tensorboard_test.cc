// SPDX-License-Identifier: MIT
// TensorBoard event files: CRC32C, record framing, the reader, and a real run's scalars.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include "tensorboard.h"

namespace fs = std::filesystem;
using namespace xplore::kernel;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("xplore_tb_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

fs::path only_event_file(const fs::path& dir) {
  fs::path found;
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind("events.out.tfevents.", 0) == 0) {
      found = e.path();
      ++n;
    }
  EXPECT_EQ(n, 1) << "expected one event file in " << dir;
  return found;
}

TEST(Crc32c, matches_the_standard_check_value) {
  const char* text = "123456789";
  EXPECT_EQ(crc32c(reinterpret_cast<const std::uint8_t*>(text), 9), 0xE3069283u);
  const std::uint8_t zeros[32] = {};
  EXPECT_EQ(crc32c(zeros, 32), 0x8A9136AAu);  // RFC 3720's 32 zero bytes
}

TEST(EventFile, scalars_round_trip_through_the_reader) {
  const auto dir = fresh_dir("roundtrip");
  {
    EventWriter w(dir);
    w.add_scalar("eval_return", 1000, -150.25f, 1.7e9);
    w.add_scalar("learner/critic_loss", 1000, 0.5f, 1.7e9);
    w.add_scalar("eval_return", 2000, -120.0f, 1.7e9 + 5);
  }
  const auto events = read_scalar_events(only_event_file(dir));
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[0].tag, "eval_return");
  EXPECT_EQ(events[0].step, 1000);
  EXPECT_FLOAT_EQ(events[0].value, -150.25f);
  EXPECT_DOUBLE_EQ(events[2].wall_time, 1.7e9 + 5);
  EXPECT_EQ(events[1].tag, "learner/critic_loss");
  fs::remove_all(dir);
}

TEST(EventFile, a_flipped_byte_is_caught_by_the_crc) {
  const auto dir = fresh_dir("corrupt");
  {
    EventWriter w(dir);
    w.add_scalar("x", 1, 1.0f, 0);
  }
  const auto file = only_event_file(dir);
  std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(-6, std::ios::end);
  char c;
  f.get(c);
  f.seekp(-6, std::ios::end);
  f.put(static_cast<char>(c ^ 0x40));
  f.close();
  try {
    read_scalar_events(file);
    FAIL() << "a corrupt record was read without complaint";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("CRC mismatch"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(EventFile, resuming_keeps_earlier_steps_and_drops_later_ones) {
  const auto dir = fresh_dir("resume");
  {
    EventWriter w(dir);
    for (int step : {100, 200, 300}) w.add_scalar("eval_return", step, static_cast<float>(step), 0);
  }
  {
    EventWriter resumed(dir, 200);  // the checkpoint was at step 200
    resumed.add_scalar("eval_return", 300, 301.0f, 0);
  }
  const auto events = read_scalar_events(only_event_file(dir));
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[0].step, 100);
  EXPECT_EQ(events[1].step, 200);
  EXPECT_EQ(events[2].step, 300);
  EXPECT_FLOAT_EQ(events[2].value, 301.0f) << "the step after the checkpoint must be the resumed run's";
  fs::remove_all(dir);
}

TEST(EventFile, a_real_run_writes_every_metrics_value) {
  const auto dir = fresh_dir("run");
  const std::string cmd = std::string(XPLORE_BIN) + " run " + XPLORE_CLI_DATA + "/tiny.toml --set run.output=" +
                          dir.string() + " >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const fs::path run = dir / "tiny" / "seed3";
  std::map<std::pair<std::string, std::int64_t>, float> scalars;
  for (const auto& e : read_scalar_events(only_event_file(run))) scalars[{e.tag, e.step}] = e.value;
  // compare with metrics.csv, column by column
  std::ifstream csv(run / "metrics.csv");
  std::string header, line;
  std::getline(csv, header);
  std::vector<std::string> columns;
  std::stringstream hs(header);
  for (std::string c; std::getline(hs, c, ',');) columns.push_back(c);
  int compared = 0;
  while (std::getline(csv, line)) {
    std::stringstream ls(line);
    std::vector<std::string> cells;
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    const auto step = std::stoll(cells[0]);
    for (std::size_t i = 1; i < cells.size(); ++i) {
      if (cells[i].empty()) continue;
      auto it = scalars.find({columns[i], step});
      ASSERT_NE(it, scalars.end()) << columns[i] << " at step " << step << " missing from the event file";
      EXPECT_FLOAT_EQ(it->second, static_cast<float>(std::stod(cells[i]))) << columns[i];
      ++compared;
    }
  }
  EXPECT_GT(compared, 10);
  fs::remove_all(dir);
}

}  // namespace
