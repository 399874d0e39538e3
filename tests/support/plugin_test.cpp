#include "support/plugin_test.hpp"

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>

#include "gibbsflock/config.hpp"
#include "gibbsflock/run.hpp"

namespace gibbsflock::testing {

namespace {
// Before any test runs (a test may call make<I> before registry()): the kit's builders load the
// build tree's plugins and nothing else.
const bool kBuildTreePlugins = [] {
  use_plugin_dirs({GIBBSFLOCK_TEST_PLUGIN_DIR});
  return true;
}();
}  // namespace

Registry& registry() {
  use_plugin_dirs({GIBBSFLOCK_TEST_PLUGIN_DIR});
  return plugin_registry();
}

namespace {
std::vector<std::string>& temp_dirs() {
  static std::vector<std::string> dirs;
  return dirs;
}
void remove_temp_dirs() {
  std::error_code ec;
  for (const auto& x : temp_dirs()) std::filesystem::remove_all(x, ec);
}
}  // namespace

std::string read_file(const std::string& path) { return read_file_text(path); }

std::string temp_dir(const std::string& tag) {
  namespace fs = std::filesystem;
  static std::mutex mu;
  std::lock_guard<std::mutex> lock(mu);
  std::string tmpl = (fs::temp_directory_path() / ("gibbsflock_" + tag + "_XXXXXX")).string();
  char* d = mkdtemp(tmpl.data());
  if (!d) throw std::runtime_error("mkdtemp failed");
  if (temp_dirs().empty()) std::atexit(remove_temp_dirs);
  temp_dirs().push_back(d);
  return d;
}

int run_cli(const std::string& args, std::string* output) {
  const std::string cmd = std::string(GIBBSFLOCK_CLI) + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return -1;
  std::string out;
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  const int status = pclose(pipe);
  if (output) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace gibbsflock::testing
