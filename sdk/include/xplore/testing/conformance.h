// SPDX-License-Identifier: MIT
// The conformance suites' test cases: what a component under test is and how to make it.
//
// Every component, first-party or third-party, runs the same GoogleTest suites
// (EnvConformance, LearnerConformance, ExplorerConformance). A runner registers cases
// before InitGoogleTest; `xplore check` does this for every component of a plugin file,
// and a plugin author may do it in a test program of their own:
//
//   xplore::testing::add_env_case({"my/Env-v0", [] { return std::make_shared<MyEnv>(); }});
//   ::testing::InitGoogleTest(&argc, argv);
//   return RUN_ALL_TESTS();
#pragma once

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "xplore/env.h"
#include "xplore/explorer.h"
#include "xplore/learner.h"

namespace xplore::testing {

struct EnvCase {
  std::string name;                            // the component id
  std::function<std::shared_ptr<Env>()> make;  // a fresh instance with default parameters
};

struct LearnerCase {
  std::string name;       // "id on spec-name"
  EnvSpec spec;           // the spaces the learner is made for
  std::function<std::shared_ptr<Learner>(std::uint64_t seed)> make;
};

// An explorer with the primary learner it drives (kept alive beside it).
struct ExplorerRig {
  std::shared_ptr<Learner> learner;
  std::shared_ptr<Explorer> explorer;
};

struct ExplorerCase {
  std::string name;  // "id with learner-id on spec-name"
  EnvSpec spec;
  std::size_t batch_size = 16;
  std::function<ExplorerRig(std::uint64_t seed)> make;
};

void add_env_case(EnvCase c);
void add_learner_case(LearnerCase c);
void add_explorer_case(ExplorerCase c);
const std::vector<EnvCase>& env_cases();
const std::vector<LearnerCase>& learner_cases();
const std::vector<ExplorerCase>& explorer_cases();

// Small specs the learner and explorer suites run on, one per kind of action space.
// Each has a name ("box3-to-box1", ...). Components may reject a spec they do not
// support by throwing from their factory; the runner then skips that pairing.
struct NamedSpec {
  std::string name;
  EnvSpec spec;
};
std::vector<NamedSpec> standard_specs();

// How gtest prints a case: its name in quotes.
void PrintTo(const EnvCase& c, std::ostream* os);
void PrintTo(const LearnerCase& c, std::ostream* os);
void PrintTo(const ExplorerCase& c, std::ostream* os);

// A gtest-safe test name for case `index` named `name` (letters, digits and '_').
std::string test_name(const std::string& name, std::size_t index);

// Fills a batch with random transitions drawn inside the spec's spaces.
void fill_random_batch(const EnvSpec& spec, Rng& rng, Batch& batch);

// A gtest event listener printing one readable line per check and a summary, for
// `xplore check`; install it in place of the default printer.
class ReportPrinter;
void use_report_printer();

}  // namespace xplore::testing
