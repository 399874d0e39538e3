// gibbsflock new KIND NAME [--out DIR]: writes a buildable out-of-tree plugin project
// (scaffold.cpp): the plugin, its test, a CMakeLists.txt, a preset and a scene.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "commands.hpp"
#include "gibbsflock/cli/common.hpp"
#include "gibbsflock/errors.hpp"
#include "scaffold.hpp"

namespace fs = std::filesystem;

namespace gibbsflock::cli {

namespace {

struct NewArgs {
  std::string kind, name, out;
};

// A type name is also a file name, a CMake target and (CamelCased) a C++ class name.
bool valid_type_name(const std::string& name) {
  if (name.empty() || name.size() > 64 || !std::islower(static_cast<unsigned char>(name[0]))) return false;
  for (char c : name)
    if (!(std::islower(static_cast<unsigned char>(c)) || std::isdigit(static_cast<unsigned char>(c)) || c == '_'))
      return false;
  return true;
}

void write_new_file(const fs::path& path, const std::string& text) {
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out || ec) throw OutputError("cannot write " + path.string());
}

int run_new(const NewArgs& a) {
  const auto& kinds = scaffold_kinds();
  if (std::find(kinds.begin(), kinds.end(), a.kind) == kinds.end()) {
    std::string known;
    for (const auto& k : kinds) known += (known.empty() ? "" : ", ") + k;
    throw ConfigError(SourceLoc{"new " + a.kind, 0, 0}, "",
                      "cannot write a project for kind '" + a.kind + "'. Kinds it can write: " + known + ".");
  }
  if (!valid_type_name(a.name))
    throw ConfigError(SourceLoc{"new " + a.kind + " " + a.name, 0, 0}, "",
                      "a plugin name is lower case letters, digits and '_', starting with a letter (e.g. ceiling_penalty)");
  const fs::path dir = a.out.empty() ? fs::path(a.name) : fs::path(a.out);
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_empty(dir, ec))
    throw OutputError(dir.string() + " exists and is not empty: `new` writes into a new folder only");
  const auto files = scaffold_files(a.kind, a.name);
  for (const auto& [path, text] : files) write_new_file(dir / path, text);
  std::cout << "wrote the " << a.kind << " plugin project " << a.name << " in " << dir.string() << ":\n";
  for (const auto& [path, text] : files) std::cout << "  " << path << "\n";
  std::cout << "next:\n"
            << "  cmake -S " << dir.string() << " -B " << (dir / "build").string()
            << " -DCMAKE_PREFIX_PATH=<gibbsflock's install prefix>\n"
            << "  cmake --build " << (dir / "build").string() << " && ctest --test-dir " << (dir / "build").string()
            << "\n"
            << "  GIBBSFLOCK_PLUGIN_PATH=" << (dir / "build" / "plugins").string() << " gibbsflock run "
            << (dir / "scene.yaml").string() << "\n";
  return kOk;
}

}  // namespace

Command new_command() {
  return options_command<NewArgs>(
      "new", "write a buildable out-of-tree plugin project: gibbsflock new energy|sampler NAME [--out DIR]",
      kOrderNew,
      [](CLI::App& cmd, NewArgs& a) {
        cmd.add_option("kind", a.kind, "the plugin kind: energy or sampler")->required();
        cmd.add_option("name", a.name, "the plugin's type name (lower case, digits, _)")->required();
        cmd.add_option("--out", a.out, "the project folder (default ./NAME); must not exist or be empty");
      },
      [](const NewArgs& a, Context&) { return run_new(a); });
}

}  // namespace gibbsflock::cli
