// Plugin discovery and loading. The manifest handshake (ABI version, struct
// sizes, build fingerprint) runs before any other field is read.
#include "gibbsflock/registry.hpp"

#include <dlfcn.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "gibbsflock/config.hpp"
#include "gibbsflock/energy.hpp"
#include "gibbsflock/plugin_checks.hpp"
#include "gibbsflock/sha256.hpp"

namespace fs = std::filesystem;

namespace gibbsflock {

namespace {
// True when `file` lies in `folder` or below it (both resolved: symlinks, "..").
bool inside_folder(const fs::path& file, const fs::path& folder) {
  std::error_code ec;
  const fs::path f = fs::weakly_canonical(file, ec);
  if (ec) return false;
  const fs::path d = fs::weakly_canonical(folder, ec);
  if (ec || d.empty()) return false;
  const fs::path rel = f.lexically_relative(d);
  return !rel.empty() && *rel.begin() != "..";
}

const char* article(const std::string& word) { return word.find_first_of("aeiou") == 0 ? "an" : "a"; }
}  // namespace

std::vector<std::string> Registry::default_search_path(const std::vector<std::string>& explicit_paths) {
  std::vector<std::string> dirs = explicit_paths;
  if (const char* env = std::getenv("GIBBSFLOCK_PLUGIN_PATH")) {
    std::string s = env;
    size_t start = 0;
    while (start <= s.size()) {
      const size_t colon = s.find(':', start);
      const std::string part = s.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
      if (!part.empty()) dirs.push_back(part);  // an empty entry would mean the current directory: skipped
      if (colon == std::string::npos) break;
      start = colon + 1;
    }
  }
  // Beside the running executable (a relocated install), then the build tree (only for an
  // executable of that build tree: an installed copy must not pick up the builder's stale
  // plugins), then the install prefix.
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path rel = exe.parent_path().parent_path() / GIBBSFLOCK_LIBDIR_NAME / "gibbsflock" / "plugins";
    if (fs::is_directory(rel, ec)) dirs.push_back(rel.lexically_normal().string());
  }
  if (!ec && inside_folder(exe, GIBBSFLOCK_BUILD_ROOT)) dirs.emplace_back(GIBBSFLOCK_BUILD_PLUGIN_DIR);
  dirs.emplace_back(GIBBSFLOCK_INSTALL_PLUGIN_DIR);
  // The same folder twice would only be searched twice.
  std::vector<std::string> unique;
  for (const auto& d : dirs) {
    const std::string norm = fs::path(d).lexically_normal().string();
    if (std::find(unique.begin(), unique.end(), norm) == unique.end()) unique.push_back(norm);
  }
  return unique;
}

namespace {
bool writable_by_others(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) return false;
  return (st.st_mode & S_IWOTH) != 0;
}

// The library's SHA-256; an unreadable file is a load error (listed as not loaded), not a fault.
std::string library_digest(const fs::path& real) {
  try {
    return sha256_file_hex(real.string());
  } catch (const std::runtime_error& e) {
    throw PluginLoadError(e.what());
  }
}

// The first of the file and its folders (after resolving symlinks) that other
// users could change: writable by others, and for a folder without the sticky
// bit (which stops others from replacing entries they do not own, as in /tmp).
std::string tamperable(const fs::path& real) {
  if (writable_by_others(real.string())) return real.string();
  for (fs::path dir = real.parent_path(); !dir.empty(); dir = dir.parent_path()) {
    struct stat st {};
    if (stat(dir.c_str(), &st) == 0 && (st.st_mode & S_IWOTH) != 0 && (st.st_mode & S_ISVTX) == 0) return dir.string();
    if (dir == dir.root_path()) break;
  }
  return {};
}
}  // namespace

const std::vector<ParamSpec>& Registry::kind_parameters(const std::string& kind) {
  static const std::vector<ParamSpec> energy = {
      ParamSpec::boolean(Energy::kEnabled, true,
                         "false leaves this term out, as if the entry were not listed (declared by the host)")
          .not_tunable(),
  };
  static const std::vector<ParamSpec> none;
  return kind == Energy::kKind ? energy : none;
}

namespace {
// An entry's declarations: its own, then its kind's (Registry::kind_parameters).
std::vector<ParamSpec> declarations(const FactoryEntry& e, const std::string& path) {
  const std::string what = std::string(e.kind) + " '" + e.type + "'";
  std::vector<ParamSpec> own;
  try {
    own = e.parameters();
  } catch (const std::exception& ex) {  // e.g. a binding whose member does not fit (gibbsflock/bind.hpp)
    throw PluginLoadError(path + ": the declarations of " + what + ": " + ex.what());
  }
  for (const ParamSpec& host : Registry::kind_parameters(e.kind)) {
    for (const ParamSpec& spec : own)
      if (spec.name == host.name)
        throw PluginLoadError(path + ": " + what + " declares '" + spec.name + "', which the host declares for every " +
                              e.kind);
    own.push_back(host);
  }
  return own;
}
}  // namespace

void Registry::load_directories(const std::vector<std::string>& dirs) {
  for (const auto& dir : dirs) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    searched_.push_back(dir);
    std::vector<fs::path> files;
    for (const auto& ent : fs::directory_iterator(dir, ec)) {
      const std::string name = ent.path().filename().string();
      if (name.rfind("libgibbsflock_", 0) == 0 && ent.path().extension() == ".so") files.push_back(ent.path());
    }
    std::sort(files.begin(), files.end());  // deterministic load order
    for (const auto& f : files) {
      const std::string name = f.filename().string();
      if (loaded_files_.count(name)) continue;  // shadowed by an earlier folder
      try {
        load_library(f.string());
      } catch (const PluginLoadError& e) {
        if (std::string(e.what()).rfind("duplicate ", 0) == 0) throw;
        failures_.emplace_back(f.string(), e.what());
        loaded_files_[name] = f.string();  // do not retry it from a later folder
      }
    }
  }
}

void Registry::load_library(const std::string& path) {
  const std::string name = fs::path(path).filename().string();
  if (auto it = loaded_files_.find(name); it != loaded_files_.end() && it->second == path) return;  // already loaded
  if (!fs::exists(path)) throw PluginLoadError("plugin library not found: " + path);
  std::error_code rec;
  const fs::path real = fs::canonical(path, rec);
  if (rec) throw PluginLoadError("cannot resolve plugin library " + path + ": " + rec.message());
  const std::string real_name = real.filename().string();
  if (real_name.rfind("libgibbsflock_", 0) != 0 || real.extension() != ".so")
    throw PluginLoadError("refusing plugin library " + path + ": it resolves to " + real.string() +
                          ", which is not named libgibbsflock_*.so");
  if (const std::string weak = tamperable(real); !weak.empty())
    throw PluginLoadError("refusing plugin library " + path + ": " + weak +
                          (weak == real.string() ? " is" : " (a folder on its path) is") +
                          " writable by other users");
  dlerror();
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
  if (!handle) {
    const char* err = dlerror();
    throw PluginLoadError("cannot load plugin library " + path + ": " + (err ? err : "unknown dlopen error"));
  }
  std::shared_ptr<const void> lib(handle, [](const void* h) { dlclose(const_cast<void*>(h)); });
  dlerror();
  void* sym = dlsym(handle, GIBBSFLOCK_MANIFEST_SYMBOL);
  if (!sym) {
    throw PluginLoadError(path + " is not a gibbsflock plugin: it does not export `" GIBBSFLOCK_MANIFEST_SYMBOL
                          "` (write GIBBSFLOCK_PLUGIN(...) once in the library)");
  }
  using ManifestFn = const Manifest* (*)(uint32_t);
  const Manifest* m = reinterpret_cast<ManifestFn>(sym)(GIBBSFLOCK_PLUGIN_ABI_VERSION);
  if (!m) throw PluginLoadError(path + ": the manifest function returned null");
  if (m->abi_version != GIBBSFLOCK_PLUGIN_ABI_VERSION)
    throw PluginLoadError("plugin library " + path + " has ABI version " + std::to_string(m->abi_version) +
                          ", this host expects " + std::to_string(GIBBSFLOCK_PLUGIN_ABI_VERSION) +
                          "; rebuild the plugin against this gibbsflock");
  if (m->manifest_size != sizeof(Manifest) || m->entry_size != sizeof(FactoryEntry))
    throw PluginLoadError("plugin library " + path + " was built with a different manifest layout; rebuild it");
  const char* fp = m->fingerprint ? m->fingerprint : "";
  if (std::strcmp(fp, GIBBSFLOCK_BUILD_FINGERPRINT) != 0) {
    const std::string why = "plugin library " + path + " was built differently (" + fp + ") from this host (" +
                            GIBBSFLOCK_BUILD_FINGERPRINT +
                            "); rebuild it with the same compiler (family and major version) and flags as gibbsflock";
    remember_refused_types(*m, why);
    throw PluginLoadError(why);
  }
  // Check the whole manifest before registering any of it.
  const std::string sha256 = library_digest(real);  // what was loaded, for the results' provenance
  std::vector<PluginInfo> infos;
  for (uint32_t k = 0; k < m->count; ++k) {
    const FactoryEntry& e = m->entries[k];
    if (!e.kind || !e.type || !e.create || !e.destroy || !e.parameters)
      throw PluginLoadError(path + ": manifest entry " + std::to_string(k) + " is incomplete");
    PluginInfo info;
    info.kind = e.kind;
    info.type = e.type;
    info.summary = e.summary ? e.summary : "";
    info.library_path = real.string();  // canonical: one file, one provenance, however its folder is named
    info.sha256 = sha256;
    info.fingerprint = fp;
    info.abi_version = m->abi_version;
    info.parameters = declarations(e, path);
    info.entry = &e;
    info.library = lib;
    const auto key = std::make_pair(info.kind, info.type);
    if (auto it = plugins_.find(key); it != plugins_.end())
      throw PluginLoadError("duplicate " + info.kind + " type '" + info.type + "': defined by " +
                            it->second.library_path + " and by " + path);
    for (const auto& other : infos)
      if (other.kind == info.kind && other.type == info.type)
        throw PluginLoadError("duplicate " + info.kind + " type '" + info.type + "' twice in " + path);
    infos.push_back(std::move(info));
  }
  for (auto& info : infos) {
    auto key = std::make_pair(info.kind, info.type);
    plugins_.emplace(std::move(key), std::move(info));
  }
  loaded_files_[name] = path;
}

const PluginInfo* Registry::find(const std::string& kind, const std::string& type) const {
  auto it = plugins_.find({kind, type});
  return it == plugins_.end() ? nullptr : &it->second;
}

std::vector<std::string> Registry::types_of(const std::string& kind) const {
  std::vector<std::string> out;
  for (const auto& [key, info] : plugins_)
    if (key.first == kind) out.push_back(key.second);
  return out;
}

// A refused library's manifest has this host's layout (only its fingerprint differs), so its
// entries' kind and type can still be read; nothing else of it is touched.
void Registry::remember_refused_types(const Manifest& m, const std::string& why) {
  for (uint32_t k = 0; k < m.count && m.entries; ++k)
    if (m.entries[k].kind && m.entries[k].type) refused_[{m.entries[k].kind, m.entries[k].type}] = why;
}

// Why the library that would supply (kind, type) was not loaded: recorded from its manifest, or
// guessed from its file name (libgibbsflock_TYPE.so, as gibbsflock_add_plugin names it). Empty if none.
std::string Registry::refusal_for(const std::string& kind, const std::string& type) const {
  if (auto it = refused_.find({kind, type}); it != refused_.end()) return it->second;
  for (const auto& [lib, why] : failures_)
    if (fs::path(lib).filename() == "libgibbsflock_" + type + ".so") return why;
  return {};
}

const PluginInfo& Registry::require(const std::string& kind, const std::string& type, const SourceLoc& loc,
                                    const std::string& path) const {
  if (const PluginInfo* p = find(kind, type)) return *p;
  const std::string where = ConfigError(loc, path, "").what();
  if (const std::string why = refusal_for(kind, type); !why.empty())
    throw PluginLoadError(where + kind + " type '" + type + "' is in a plugin library that could not be loaded: " + why);
  const auto known = types_of(kind);
  std::string msg;
  for (const auto& [key, info] : plugins_)
    if (key.second == type) msg = "'" + type + "' is " + article(key.first) + " " + key.first + " plugin, not " +
                                  article(kind) + " " + kind + ".";
  if (msg.empty()) {
    msg = "Unknown " + kind + " plugin type '" + type + "'.";
    const std::string hint = nearest_name(type, known);
    if (!hint.empty()) msg += " Did you mean '" + hint + "'?";
  }
  msg += " Known " + kind + " types: ";
  if (known.empty()) msg += "(none found)";
  for (size_t k = 0; k < known.size(); ++k) msg += (k ? ", " : "") + known[k];
  msg += ". Searched:";
  for (const auto& d : searched_) msg += " " + d;
  for (const auto& [lib, why] : failures_) msg += "\n  not loaded: " + why;
  throw ConfigError(loc, path, msg);
}

std::vector<const PluginInfo*> Registry::all() const {
  std::vector<const PluginInfo*> out;
  for (const auto& [key, info] : plugins_) out.push_back(&info);
  return out;
}

Owned<Plugin> Registry::instantiate(const PluginInfo& info) const {
  Plugin* p = info.entry->create();
  if (!p) throw PluginLoadError(info.library_path + ": factory for '" + info.type + "' returned null");
  PluginDeleter d;
  d.destroy = info.entry->destroy;
  d.library = info.library;
  return Owned<Plugin>(p, std::move(d));
}

}  // namespace gibbsflock

namespace gibbsflock {

Owned<Plugin> HostBuildContext::create_plugin(const PluginEntry& entry) const {
  const PluginInfo& info = registry_.require(entry.kind, entry.type, entry.loc, entry.params.path);
  Owned<Plugin> p = registry_.instantiate(info);
  p->set_identity(entry.type, entry.name);
  try {
    p->configure(entry.params, *this);
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    throw ConfigError(entry.loc, entry.params.path, "plugin '" + entry.type + "' (" + info.library_path +
                                                        ") failed to configure: " + e.what());
  }
  if (check_plugins_) return checked_plugin(entry.kind, std::move(p));
  return p;
}

std::shared_ptr<void> HostBuildContext::group_shared(const std::string& key,
                                                     const std::function<std::shared_ptr<void>()>& make) const {
  auto it = shared_.find(key);
  if (it == shared_.end()) it = shared_.emplace(key, make()).first;
  return it->second;
}

}  // namespace gibbsflock
