// The plugin contract: base class, build context, manifest and the macro that
// writes a library's one exported symbol.
//
// A plugin library exports exactly one extern "C" function,
// `gibbsflock_plugin_manifest`, returning a static manifest. The host checks
// its ABI version, struct sizes and build fingerprint before it reads any
// other field (the gz-plugin handshake), then creates objects through the
// factories. Objects are destroyed by the library that made them, and each
// object keeps its library loaded.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "gibbsflock/params.hpp"
#include "gibbsflock/plant.hpp"
#include "gibbsflock/types.hpp"

// Bumped on any change to an interface header, a struct that crosses the
// boundary or the manifest layout. Exact match required.
// What each version changed: docs/plugins.md, "ABI versions".
#define GIBBSFLOCK_PLUGIN_ABI_VERSION 9u

#define GIBBSFLOCK_STR2(x) #x
#define GIBBSFLOCK_STR(x) GIBBSFLOCK_STR2(x)
#if defined(__AVX512F__)
#define GIBBSFLOCK_SIMD "avx512"
#elif defined(__AVX2__)
#define GIBBSFLOCK_SIMD "avx2"
#elif defined(__AVX__)
#define GIBBSFLOCK_SIMD "avx"
#else
#define GIBBSFLOCK_SIMD "sse2"
#endif
#if defined(__clang__)
#define GIBBSFLOCK_COMPILER "clang" GIBBSFLOCK_STR(__clang_major__)
#elif defined(__GNUC__)
#define GIBBSFLOCK_COMPILER "gcc" GIBBSFLOCK_STR(__GNUC__)
#else
#define GIBBSFLOCK_COMPILER "unknown"
#endif
#ifndef _GLIBCXX_USE_CXX11_ABI
#define _GLIBCXX_USE_CXX11_ABI 0
#endif
#if defined(__FMA__)
#define GIBBSFLOCK_FMA "fma"
#else
#define GIBBSFLOCK_FMA "nofma"
#endif
// What must agree between host and plugin beyond the ABI number: compiler
// family, libstdc++ string ABI, Eigen version and alignment, SIMD flags
// (mixed -mavx builds silently break Eigen's fixed-size alignment).
#define GIBBSFLOCK_BUILD_FINGERPRINT                                                          \
  GIBBSFLOCK_COMPILER ";cxx11abi=" GIBBSFLOCK_STR(_GLIBCXX_USE_CXX11_ABI) ";eigen=" GIBBSFLOCK_STR( \
      EIGEN_WORLD_VERSION) "." GIBBSFLOCK_STR(EIGEN_MAJOR_VERSION) "." GIBBSFLOCK_STR(               \
      EIGEN_MINOR_VERSION) ";align=" GIBBSFLOCK_STR(EIGEN_MAX_STATIC_ALIGN_BYTES) ";simd=" GIBBSFLOCK_SIMD \
      ";" GIBBSFLOCK_FMA ";scalar=double"

#define GIBBSFLOCK_EXPORT extern "C" __attribute__((visibility("default")))

namespace gibbsflock {

class BuildContext;
class World;

// Base of every plugin object. Interfaces (Energy, Sampler, ...) derive from it
// with single inheritance, so the host may static_cast after checking the kind.
class Plugin {
 public:
  virtual ~Plugin();
  // Called once, with parameters already validated against the declaration.
  // Throw ConfigError (via params.fail) for cross-field problems.
  virtual void configure(const Params& params, const BuildContext& ctx) = 0;

  const std::string& instance_name() const { return instance_name_; }
  const std::string& type_name() const { return type_name_; }
  void set_identity(std::string type, std::string instance) {
    type_name_ = std::move(type);
    instance_name_ = std::move(instance);
  }

 private:
  std::string type_name_;
  std::string instance_name_;
};

// Destroys an object in the library that allocated it and keeps that library
// loaded for as long as the object lives.
struct PluginDeleter {
  void (*destroy)(Plugin*) = nullptr;
  std::shared_ptr<const void> library;
  template <class T>
  void operator()(T* p) const {
    if (p) destroy(static_cast<Plugin*>(p));
  }
};
template <class I>
using Owned = std::unique_ptr<I, PluginDeleter>;

// What the host tells a plugin about the scene it is being built for.
struct SceneInfo {
  std::string scene_name;
  std::string scene_dir;  // folder of the scene file, for relative paths
  uint64_t seed = 1;
  double dt = 0.05;
  double duration = 80.0;
  Limits limits;
  Plant plant;  // the motion model the host integrates with (plant.hpp): predict with it
  Vec3 arena_min = Vec3::Zero();
  Vec3 arena_max = Vec3::Zero();
  // Set when the plugin belongs to a group (references, controllers).
  std::string group;
  int group_index = -1;
  int group_count = 0;
  // Sizes a controller can allocate its buffers for at configure time (set for
  // controllers; a sensing model gets robot_count and threads): robots in the scene, and the most beta-points one robot of
  // this group can perceive in a step (one per static shape, every moving
  // obstacle, every robot of the other groups).
  int robot_count = 0;
  int max_obstacle_points = 0;
  int threads = 1;  // how many controllers of the scene may run at once
  Vec3 start = Vec3::Zero();
  Vec3 goal = Vec3::Zero();
  const World* world = nullptr;  // static obstacles, for planners (null while obstacles are built)
};

class BuildContext {
 public:
  virtual ~BuildContext();
  virtual const SceneInfo& scene() const = 0;
  // Builds a nested plugin (a controller's sampler or energies).
  virtual Owned<Plugin> create_plugin(const PluginEntry& entry) const = 0;
  // One object per (group, key), shared by every plugin that asks for it while
  // the group is built (e.g. a cache the robots of a group fill together within
  // one step). `make` runs on the first request only. The host never looks
  // inside; the plugins own its thread safety.
  virtual std::shared_ptr<void> group_shared(const std::string& key,
                                             const std::function<std::shared_ptr<void>()>& make) const = 0;

  template <class I>
  Owned<I> create(const PluginEntry& entry) const {
    Owned<Plugin> p = create_plugin(entry);
    if (entry.kind != I::kKind) throw ConfigError(entry.loc, entry.params.path, "expected a plugin of kind '" + std::string(I::kKind) + "', got '" + entry.kind + "'");
    PluginDeleter d = p.get_deleter();
    return Owned<I>(static_cast<I*>(p.release()), std::move(d));
  }
};

// ---- manifest (crosses the dlopen boundary) ----
struct FactoryEntry {
  const char* kind;      // "energy" | "sampler" | "obstacle" | "controller" | "reference" | "sensing"
  const char* type;      // the name written as `type:` in YAML
  const char* summary;   // one line, for `gibbsflock plugins`
  std::vector<ParamSpec> (*parameters)();
  Plugin* (*create)();
  void (*destroy)(Plugin*);
};

struct Manifest {
  uint32_t abi_version;
  uint32_t manifest_size;
  uint32_t entry_size;
  const char* fingerprint;
  const char* library;
  uint32_t count;
  const FactoryEntry* entries;
};

// A plugin class's declarations: its `parameters()` if it has one (the form
// out-of-tree plugins written before bind.hpp use), else those of its
// `bindings()` (gibbsflock/bind.hpp), else none.
template <class T>
std::vector<ParamSpec> declared_parameters() {
  if constexpr (requires { T::parameters(); }) {
    return T::parameters();
  } else if constexpr (requires { T::bindings().specs(); }) {
    return T::bindings().specs();
  } else {
    return {};
  }
}

template <class T>
Plugin* create_plugin_object() {
  return static_cast<Plugin*>(new T());
}
template <class T>
void destroy_plugin_object(Plugin* p) {
  delete static_cast<T*>(p);
}

}  // namespace gibbsflock

#define GIBBSFLOCK_MANIFEST_SYMBOL "gibbsflock_plugin_manifest"

// One entry of a library's manifest; its declarations: declared_parameters<Class>.
#define GIBBSFLOCK_ENTRY(Class, TypeName, Summary)                                                     \
  ::gibbsflock::FactoryEntry {                                                                         \
    Class::kKind, TypeName, Summary, &::gibbsflock::declared_parameters<Class>,                          \
        &::gibbsflock::create_plugin_object<Class>, &::gibbsflock::destroy_plugin_object<Class>          \
  }

// Writes the library's only exported symbol. Use once per library.
#define GIBBSFLOCK_PLUGIN_LIBRARY(LibraryName, ...)                                            \
  GIBBSFLOCK_EXPORT const ::gibbsflock::Manifest* gibbsflock_plugin_manifest(uint32_t) {       \
    static const ::gibbsflock::FactoryEntry entries[] = {__VA_ARGS__};                         \
    static const ::gibbsflock::Manifest manifest{                                              \
        GIBBSFLOCK_PLUGIN_ABI_VERSION, sizeof(::gibbsflock::Manifest), sizeof(::gibbsflock::FactoryEntry), \
        GIBBSFLOCK_BUILD_FINGERPRINT, LibraryName,                                             \
        static_cast<uint32_t>(sizeof(entries) / sizeof(entries[0])), entries};                 \
    return &manifest;                                                                          \
  }

// The common case: one plugin, one library.
#define GIBBSFLOCK_PLUGIN(Class, TypeName, Summary) \
  GIBBSFLOCK_PLUGIN_LIBRARY(TypeName, GIBBSFLOCK_ENTRY(Class, TypeName, Summary))
