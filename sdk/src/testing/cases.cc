// SPDX-License-Identifier: MIT
// Registered conformance cases, the standard specs, random batches and the report printer.
#include <gtest/gtest.h>

#include <cctype>
#include <cstdio>

#include "xplore/testing/conformance.h"

namespace xplore::testing {
std::vector<NamedSpec> standard_specs() {
  std::vector<NamedSpec> specs;
  EnvSpec box;
  box.observation = Space::box({-1, -1, -8}, {1, 1, 8});
  box.action = Space::box({-2}, {2});
  box.max_episode_steps = 50;
  specs.push_back({"box3-to-box1", box});
  EnvSpec box2;
  box2.observation = Space::box(5, -3, 3);
  box2.action = Space::box({-1, -0.5f}, {1, 0.5f});
  box2.max_episode_steps = 50;
  specs.push_back({"box5-to-box2", box2});
  EnvSpec disc;
  disc.observation = Space::box(6, 0, 1);
  disc.action = Space::discrete(3);
  disc.max_episode_steps = 50;
  specs.push_back({"box6-to-discrete3", disc});
  return specs;
}

std::string test_name(const std::string& name, std::size_t index) {
  std::string s;
  for (char c : name) s += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return s + "_" + std::to_string(index);
}

void fill_random_batch(const EnvSpec& spec, Rng& rng, Batch& batch) {
  for (std::size_t r = 0; r < batch.size(); ++r) {
    spec.observation.sample(rng, batch.obs(r));
    spec.action.sample(rng, batch.action(r));
    spec.observation.sample(rng, batch.next_obs(r));
    batch.reward()[r] = rng.uniform(-1, 1);
    batch.terminated()[r] = rng.uniform() < 0.1f ? 1.0f : 0.0f;
  }
}

// One line per check: "PASS  classic/Pendulum-v1  same_seed_same_rollout"; failures
// print their messages under the line.
class ReportPrinter : public ::testing::EmptyTestEventListener {
 public:
  void OnTestPartResult(const ::testing::TestPartResult& r) override {
    if (r.failed()) messages_ += std::string("      ") + r.message() + "\n";
  }
  void OnTestEnd(const ::testing::TestInfo& info) override {
    const auto* result = info.result();
    const char* verdict = result->Skipped() ? "SKIP" : result->Failed() ? "FAIL" : "PASS";
    std::string suite = info.test_suite_name();
    if (auto slash = suite.find('/'); slash != std::string::npos) suite = suite.substr(slash + 1);
    std::printf("%s  %-44s %-12s %s\n", verdict, info.value_param() ? display_name(info).c_str() : "", suite.c_str(),
                info.name());
    if (!messages_.empty()) std::printf("%s", messages_.c_str());
    messages_.clear();
    std::fflush(stdout);
  }
  void OnTestProgramEnd(const ::testing::UnitTest& u) override {
    std::printf("\n%d passed, %d failed", u.successful_test_count(), u.failed_test_count());
    if (u.skipped_test_count()) std::printf(", %d skipped", u.skipped_test_count());
    std::printf("\n");
  }

 private:
  // the parameter's printed form is the case name in quotes; show it plainly
  static std::string display_name(const ::testing::TestInfo& info) {
    std::string s = info.value_param();
    if (s.size() >= 2 && s.front() == '"' && s.back() == '"') s = s.substr(1, s.size() - 2);
    return s;
  }
  std::string messages_;
};

void use_report_printer() {
  auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
  delete listeners.Release(listeners.default_result_printer());
  listeners.Append(new ReportPrinter);
}

}  // namespace xplore::testing

namespace xplore::testing {
void PrintTo(const EnvCase& c, std::ostream* os) { *os << '"' << c.name << '"'; }
void PrintTo(const LearnerCase& c, std::ostream* os) { *os << '"' << c.name << '"'; }
void PrintTo(const ExplorerCase& c, std::ostream* os) { *os << '"' << c.name << '"'; }
}  // namespace xplore::testing
