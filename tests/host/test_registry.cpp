// The plugin ABI handshake and the registry's refusals.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "gibbsflock/config.hpp"
#include "gibbsflock/registry.hpp"
#include "gibbsflock/sha256.hpp"
#include "support/plugin_test.hpp"

namespace fs = std::filesystem;
using namespace gibbsflock;

namespace {
std::string test_plugin(const std::string& name) {
  return std::string(GIBBSFLOCK_TEST_EXTRA_PLUGIN_DIR) + "/libgibbsflock_" + name + ".so";
}
std::string load_error(Registry& r, const std::string& path) {
  try {
    r.load_library(path);
  } catch (const PluginLoadError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Registry, LoadsEveryShippedKind) {
  Registry& r = gibbsflock::testing::registry();
  EXPECT_TRUE(r.load_failures().empty()) << r.load_failures().front().second;
  for (const auto& [kind, type] : std::vector<std::pair<std::string, std::string>>{
           {"energy", "inter_robot"}, {"energy", "goal_velocity"}, {"obstacle", "door_walls"},
           {"reference", "waypoints"}, {"controller", "apf_heuristic"}}) {
    const PluginInfo* p = r.find(kind, type);
    ASSERT_NE(p, nullptr) << kind << " " << type;
    EXPECT_NE(p->library_path.find("libgibbsflock_"), std::string::npos);
  }
}

TEST(Registry, RefusesWrongAbiVersion) {
  Registry r;
  const std::string err = load_error(r, test_plugin("wrong_abi"));
  EXPECT_NE(err.find("ABI version " + std::to_string(GIBBSFLOCK_PLUGIN_ABI_VERSION + 999u)), std::string::npos) << err;
  EXPECT_NE(err.find("expects " + std::to_string(GIBBSFLOCK_PLUGIN_ABI_VERSION)), std::string::npos) << err;
  EXPECT_EQ(r.find("energy", "wrong_abi_energy"), nullptr);  // nothing of it registered
}

TEST(Registry, RefusesWrongBuildFingerprint) {
  Registry r;
  const std::string err = load_error(r, test_plugin("wrong_fingerprint"));
  EXPECT_NE(err.find("built differently"), std::string::npos) << err;
  EXPECT_NE(err.find("avx512"), std::string::npos) << err;
  EXPECT_EQ(r.find("energy", "wrong_fingerprint_energy"), nullptr);
}

TEST(Registry, RefusesLibraryWithoutManifest) {
  Registry r;
  const std::string err = load_error(r, test_plugin("no_manifest"));
  EXPECT_NE(err.find("not a gibbsflock plugin"), std::string::npos) << err;
  EXPECT_NE(err.find("gibbsflock_plugin_manifest"), std::string::npos) << err;
}

TEST(Registry, RefusesMissingFile) {
  Registry r;
  const std::string err = load_error(r, "/nonexistent/libgibbsflock_x.so");
  EXPECT_NE(err.find("not found"), std::string::npos) << err;
}

TEST(Registry, RefusesNonPluginFile) {
  const std::string dir = gibbsflock::testing::temp_dir("notso");
  const std::string path = dir + "/libgibbsflock_text.so";
  FILE* f = std::fopen(path.c_str(), "w");
  std::fputs("not an ELF file", f);
  std::fclose(f);
  Registry r;
  const std::string err = load_error(r, path);
  EXPECT_NE(err.find("cannot load plugin library"), std::string::npos) << err;
}

TEST(Registry, DuplicateTypeNamesBothLibraries) {
  Registry r;
  r.load_directories({GIBBSFLOCK_TEST_PLUGIN_DIR});
  const std::string err = load_error(r, test_plugin("duplicate_goal_velocity"));
  EXPECT_NE(err.find("duplicate energy type 'goal_velocity'"), std::string::npos) << err;
  EXPECT_NE(err.find("libgibbsflock_goal_velocity.so"), std::string::npos) << err;
  EXPECT_NE(err.find("libgibbsflock_duplicate_goal_velocity.so"), std::string::npos) << err;
}

TEST(Registry, EarlierFolderShadowsSameFileName) {
  // The same file name in two folders: the first folder wins, no duplicate error.
  Registry r;
  r.load_directories({GIBBSFLOCK_TEST_PLUGIN_DIR, GIBBSFLOCK_TEST_PLUGIN_DIR});
  EXPECT_NE(r.find("energy", "inter_robot"), nullptr);
}

TEST(Registry, UnknownTypeListsKnownOnes) {
  try {
    gibbsflock::testing::registry().require("energy", "inter_robto", SourceLoc{"scene.yaml", 12, 7}, "groups.a.controller.energies[0].type");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("scene.yaml:12:7"), std::string::npos) << m;
    // Separate sentences: the type, the hint, the known types.
    EXPECT_NE(m.find("Unknown energy plugin type 'inter_robto'. Did you mean 'inter_robot'? Known energy types: "),
              std::string::npos) << m;
    EXPECT_NE(m.find("goal_position"), std::string::npos) << m;
    EXPECT_NE(m.find("obstacle_direction"), std::string::npos) << m;
  }
}

TEST(Registry, UnknownTypeWithoutAHintIsItsOwnSentence) {
  try {
    gibbsflock::testing::registry().require("energy", "zzzzzzzzzzzz", SourceLoc{"scene.yaml", 3, 1}, "x");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("Unknown energy plugin type 'zzzzzzzzzzzz'. Known energy types: "), std::string::npos) << m;
    EXPECT_EQ(m.find("Did you mean"), std::string::npos) << m;
  }
}

TEST(Registry, TypeOfAnotherKindIsNamedAsSuch) {
  try {
    gibbsflock::testing::registry().require("sampler", "inter_robot", SourceLoc{"scene.yaml", 4, 2}, "sampler");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("scene.yaml:4:2: sampler: 'inter_robot' is an energy plugin, not a sampler. Known sampler types: "),
              std::string::npos) << m;
    EXPECT_NE(m.find("heuristic_cone"), std::string::npos) << m;
  }
}

namespace {
// A copy of a test plugin library under another file name, in a folder of its own.
std::string plugin_folder_with(const std::string& library, const std::string& file_name) {
  const std::string dir = gibbsflock::testing::temp_dir("refused");
  fs::copy_file(test_plugin(library), dir + "/" + file_name);
  return dir;
}
std::string load_error_of_require(Registry& r, const std::string& kind, const std::string& type) {
  try {
    r.require(kind, type, SourceLoc{"scene.yaml", 9, 5}, "groups.a.controller.energies[1]");
  } catch (const PluginLoadError& e) {
    return e.what();
  } catch (const ConfigError& e) {
    return std::string("ConfigError (exit 2): ") + e.what();
  }
  return "";
}
}  // namespace

// A library of another compiler found while scanning: asking for one of its types is a plugin
// load error (exit 3) giving the reason, not an unknown type (exit 2).
TEST(Registry, TypeOfALibraryBuiltDifferentlyIsALoadError) {
  Registry r;
  r.load_directories({plugin_folder_with("wrong_fingerprint", "libgibbsflock_wrong_fingerprint.so")});
  ASSERT_EQ(r.load_failures().size(), 1u);
  const std::string err = load_error_of_require(r, "energy", "wrong_fingerprint_energy");
  EXPECT_EQ(err.find("scene.yaml:9:5: groups.a.controller.energies[1]: energy type 'wrong_fingerprint_energy' is in "
                     "a plugin library that could not be loaded: plugin library "),
            0u) << err;
  EXPECT_NE(err.find("built differently (gcc12;simd=avx512;other)"), std::string::npos) << err;
  EXPECT_NE(err.find("same compiler"), std::string::npos) << err;
  // Another type is still unknown.
  EXPECT_EQ(load_error_of_require(r, "energy", "other").rfind("ConfigError (exit 2): ", 0), 0u);
}

// A library of another ABI version exposes no entries to read: the file name gibbsflock_add_plugin
// gives it (libgibbsflock_TYPE.so) names its type.
TEST(Registry, TypeNamedByARefusedLibraryFileIsALoadError) {
  Registry r;
  r.load_directories({plugin_folder_with("wrong_abi", "libgibbsflock_my_term.so")});
  const std::string err = load_error_of_require(r, "energy", "my_term");
  EXPECT_NE(err.find("energy type 'my_term' is in a plugin library that could not be loaded"), std::string::npos) << err;
  EXPECT_NE(err.find("ABI version"), std::string::npos) << err;
}

TEST(Registry, HashesEachLibraryAsLoaded) {
  const PluginInfo* p = gibbsflock::testing::registry().find("energy", "inter_robot");
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->sha256, sha256_file_hex(p->library_path));
  EXPECT_EQ(p->sha256.size(), 64u);
  EXPECT_EQ(p->abi_version, GIBBSFLOCK_PLUGIN_ABI_VERSION);
  EXPECT_EQ(p->fingerprint, GIBBSFLOCK_BUILD_FINGERPRINT);
}

TEST(Registry, ObjectsKeepTheirLibraryLoaded) {
  Registry* r = new Registry();
  r->load_directories({GIBBSFLOCK_TEST_PLUGIN_DIR});
  const PluginInfo* info = r->find("energy", "goal_velocity");
  ASSERT_NE(info, nullptr);
  std::weak_ptr<const void> lib = info->library;
  {
    Owned<Plugin> obj = r->instantiate(*info);
    delete r;  // the registry goes; the object still holds the library
    EXPECT_FALSE(lib.expired());
  }
  EXPECT_TRUE(lib.expired());  // the last object took the library with it
}

TEST(Registry, PluginsExportExactlyTheManifestSymbol) {
  // Hidden visibility: `nm -D --defined-only` shows one symbol of ours per plugin.
  for (const auto& e : fs::directory_iterator(GIBBSFLOCK_TEST_PLUGIN_DIR)) {
    const std::string path = e.path().string();
    const std::string cmd = "nm -D --defined-only " + path + " | awk '{print $3}' | grep -v '^_init$' | grep -v '^_fini$'";
    FILE* p = popen(cmd.c_str(), "r");
    ASSERT_NE(p, nullptr);
    std::string out;
    char buf[512];
    while (std::fgets(buf, sizeof buf, p)) out += buf;
    pclose(p);
    // Template instantiations of std/Eigen marked unique (u) may appear; our own symbols may not.
    std::istringstream lines(out);
    std::string sym;
    int manifests = 0;
    while (std::getline(lines, sym)) {
      if (sym == "gibbsflock_plugin_manifest") ++manifests;
      else EXPECT_EQ(sym.find("gibbsflock"), std::string::npos) << path << " exports " << sym;
    }
    EXPECT_EQ(manifests, 1) << path;
  }
}

TEST(Registry, SearchPathOrder) {
  setenv("GIBBSFLOCK_PLUGIN_PATH", "/a::/b", 1);
  const auto dirs = Registry::default_search_path({"/cli"});
  unsetenv("GIBBSFLOCK_PLUGIN_PATH");
  ASSERT_GE(dirs.size(), 5u);
  EXPECT_EQ(dirs[0], "/cli");
  EXPECT_EQ(dirs[1], "/a");
  EXPECT_EQ(dirs[2], "/b");  // the empty entry (would be the current folder) is skipped
  EXPECT_EQ(dirs[3], GIBBSFLOCK_TEST_PLUGIN_DIR);
  for (const auto& d : dirs) EXPECT_NE(d, "");
}
