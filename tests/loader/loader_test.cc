// SPDX-License-Identifier: MIT
// Loader tests: broken plugins are refused with precise reasons and the kernel goes on.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "components.h"
#include "loader.h"
#include "sha256.h"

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

// A copy of the good fixture in a fresh folder, with the given modes for folder and file.
fs::path writable_copy(const std::string& tag, fs::perms folder_perms, fs::perms file_perms) {
  const fs::path dir = fs::temp_directory_path() / ("xplore_perm_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path file = dir / "fixture_good.so";
  fs::copy_file(kFixtures / "fixture_good.so", file);
  fs::permissions(file, file_perms);
  fs::permissions(dir, folder_perms);
  return file;
}

TEST(LoaderPermissions, world_writable_file_is_refused_unless_allowed) {
  const auto file = writable_copy("file", fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                              fs::perms::others_read | fs::perms::others_exec,
                                  fs::perms::all);
  PluginLoader strict;
  EXPECT_FALSE(strict.load_file(file));
  ASSERT_EQ(strict.failures().size(), 1u);
  const auto& why = strict.failures()[0].reason;
  EXPECT_NE(why.find("the file " + file.string() + " is world-writable (mode 0777)"), std::string::npos) << why;
  EXPECT_NE(why.find("--allow-writable-plugins"), std::string::npos) << why;
  PluginLoader lenient;
  lenient.set_allow_writable(true);
  EXPECT_TRUE(lenient.load_file(file));
  fs::remove_all(file.parent_path());
}

TEST(LoaderPermissions, world_writable_folder_is_refused) {
  const auto file = writable_copy("dir", fs::perms::all, fs::perms::owner_all | fs::perms::group_read | fs::perms::others_read);
  PluginLoader strict;
  strict.load_folders({file.parent_path()});
  ASSERT_EQ(strict.failures().size(), 1u);
  EXPECT_NE(strict.failures()[0].reason.find("its folder " + file.parent_path().string() + " is world-writable"),
            std::string::npos)
      << strict.failures()[0].reason;
  EXPECT_TRUE(strict.plugins().empty());
  fs::remove_all(file.parent_path());
}

TEST(LoaderRecord, every_plugin_carries_the_sha256_of_its_file) {
  PluginLoader loader;
  ASSERT_TRUE(loader.load_file(kFixtures / "fixture_good.so"));
  const std::string cmd = "sha256sum '" + (kFixtures / "fixture_good.so").string() + "'";
  std::FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char digest[65] = "";
  ASSERT_EQ(std::fscanf(p, "%64s", digest), 1);
  pclose(p);
  EXPECT_EQ(loader.plugins()[0]->sha256, digest) << "must agree with coreutils' sha256sum";
}

TEST(Sha256, matches_the_fips_examples) {
  auto hex = [](const std::string& s) {
    return sha256_hex({reinterpret_cast<const std::uint8_t*>(s.data()), s.size()});
  };
  EXPECT_EQ(hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

}  // namespace
