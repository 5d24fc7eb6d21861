// Loader tests: broken plugins are refused with precise reasons and the kernel goes on.
#include <gtest/gtest.h>

#include <filesystem>

#include "components.h"
#include "loader.h"

namespace fs = std::filesystem;
using namespace xplore;
using namespace xplore::kernel;

namespace {

const fs::path kFixtures = XPLORE_FIXTURE_DIR;

// The recorded failure for a fixture file, or "" when it loaded.
std::string failure_of(const PluginLoader& loader, const std::string& file) {
  std::string reasons;
  for (const auto& f : loader.failures())
    if (f.path.filename() == file) reasons += f.reason + "\n";
  return reasons;
}

class LoaderTest : public ::testing::Test {
 protected:
  void SetUp() override { loader.load_folders({kFixtures}); }
  PluginLoader loader;
};

TEST_F(LoaderTest, not_a_shared_library_is_refused_with_the_reason) {
  const auto why = failure_of(loader, "fixture_not_a_library.so");
  EXPECT_NE(why.find("not a loadable shared library"), std::string::npos) << why;
}

TEST_F(LoaderTest, library_without_entry_point_is_refused) {
  const auto why = failure_of(loader, "fixture_no_entry_point.so");
  EXPECT_NE(why.find("no entry point"), std::string::npos) << why;
  EXPECT_NE(why.find("xplore_plugin_descriptor"), std::string::npos) << why;
}

TEST_F(LoaderTest, wrong_abi_version_is_refused_with_both_versions) {
  const auto why = failure_of(loader, "fixture_wrong_abi.so");
  EXPECT_NE(why.find("ABI version 999"), std::string::npos) << why;
  EXPECT_NE(why.find("kernel's ABI version " + std::to_string(kAbiVersion)), std::string::npos) << why;
}

TEST_F(LoaderTest, wrong_sdk_major_is_refused_with_both_versions) {
  const auto why = failure_of(loader, "fixture_wrong_sdk.so");
  EXPECT_NE(why.find("SDK 7.0.0"), std::string::npos) << why;
  EXPECT_NE(why.find(std::string("SDK ") + kSdkVersion), std::string::npos) << why;
}

TEST_F(LoaderTest, wrong_toolchain_is_refused) {
  const auto why = failure_of(loader, "fixture_wrong_toolchain.so");
  EXPECT_NE(why.find("cxx98"), std::string::npos) << why;
  EXPECT_NE(why.find(kToolchainTag), std::string::npos) << why;
}

TEST_F(LoaderTest, registration_that_throws_is_refused_with_its_message) {
  const auto why = failure_of(loader, "fixture_throwing_registration.so");
  EXPECT_NE(why.find("simulated failure while registering"), std::string::npos) << why;
  EXPECT_NE(why.find("fixture_throwing_registration"), std::string::npos) << why;
}

TEST_F(LoaderTest, duplicate_id_is_an_error_not_an_override) {
  int duplicates = 0;
  for (const auto& f : loader.failures())
    if (f.reason.find("duplicate component id 'fixture/Counter-v0'") != std::string::npos) ++duplicates;
  EXPECT_EQ(duplicates, 1);
  // the other components of both plugins still registered
  EXPECT_NO_THROW(loader.find("fixture/Counter-v0", ComponentKind::env));
  EXPECT_NO_THROW(loader.find("fixture/Counter2-v0", ComponentKind::env));
}

TEST_F(LoaderTest, good_plugins_still_load_beside_the_broken_ones) {
  std::vector<std::string> names;
  for (const auto& p : loader.plugins()) names.push_back(p->name);
  EXPECT_NE(std::find(names.begin(), names.end(), "fixture_good"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "fixture_throwing_factory"), names.end());
  EXPECT_EQ(loader.plugins().size(), 4u);  // good, duplicate_id, throwing_factory, nonconforming_env
  EXPECT_EQ(loader.failures().size(), 7u);  // six refused libraries and one duplicate id
}

TEST_F(LoaderTest, factory_that_throws_gives_an_error_naming_plugin_and_component) {
  const auto ref = loader.find("fixture/Throws-v0", ComponentKind::env);
  try {
    make_env(ref, Params{}, EnvContext{"test"});
    FAIL() << "expected a ComponentError";
  } catch (const ComponentError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("fixture_throwing_factory"), std::string::npos) << what;
    EXPECT_NE(what.find("fixture/Throws-v0"), std::string::npos) << what;
    EXPECT_NE(what.find("physics engine not found"), std::string::npos) << what;
  }
  // and the kernel goes on: another component of another plugin still works
  auto env = make_env(loader.find("fixture/Counter2-v0", ComponentKind::env), Params{}, EnvContext{"test"});
  std::vector<float> obs(1);
  env->reset(1, obs);
  EXPECT_EQ(obs[0], 1.0f);
}

TEST_F(LoaderTest, objects_keep_their_library_alive) {
  std::shared_ptr<Env> env;
  {
    PluginLoader local;
    ASSERT_TRUE(local.load_file(kFixtures / "fixture_good.so"));
    env = make_env(local.find("fixture/Counter-v0", ComponentKind::env), Params{}, EnvContext{"test"});
  }  // the loader and its handles are gone; the env must still hold the library
  std::vector<float> obs(1), act{0.5f};
  env->reset(2, obs);
  const auto r = env->step(act, obs);  // a virtual call into the plugin's code
  EXPECT_EQ(r.reward, 0.5f);
  EXPECT_EQ(obs[0], 3.0f);
}

TEST_F(LoaderTest, unknown_id_suggests_the_nearest_and_lists_known_ids) {
  try {
    loader.find("fixture/Countr-v0", ComponentKind::env);
    FAIL() << "expected UnknownComponent";
  } catch (const UnknownComponent& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("did you mean 'fixture/Counter-v0'"), std::string::npos) << what;
    EXPECT_NE(what.find("fixture/Counter2-v0"), std::string::npos) << what;
  }
}

TEST(LoaderFile, missing_file_is_reported) {
  PluginLoader loader;
  EXPECT_FALSE(loader.load_file(kFixtures / "does_not_exist.so"));
  ASSERT_EQ(loader.failures().size(), 1u);
  EXPECT_EQ(loader.failures()[0].reason, "no such file");
}

}  // namespace
