// The files `gibbsflock new KIND NAME` writes: a buildable out-of-tree plugin
// project (scaffold.cpp; docs/plugins.md, "Tutorial").
#pragma once
#include <string>
#include <utility>
#include <vector>

namespace gibbsflock::cli {

// The kinds `new` can write a project for.
const std::vector<std::string>& scaffold_kinds();

// (path relative to the project folder, text) of every file of a `kind` plugin named `name`
// (a valid type name: checked by the caller). Empty for a kind scaffold_kinds() lacks.
std::vector<std::pair<std::string, std::string>> scaffold_files(const std::string& kind, const std::string& name);

}  // namespace gibbsflock::cli
