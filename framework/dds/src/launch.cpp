// `gibbsflock launch`: the simulator and one node per robot on this machine.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <thread>

#include "common.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace gibbsflock::dds {

namespace {

// Children to forward a signal to (the launcher's own, by pid).
std::vector<pid_t> g_children;
volatile sig_atomic_t g_signal = 0;

void forward(int sig) {
  g_signal = sig;
  for (pid_t p : g_children)
    if (p > 0) kill(p, sig);
}

pid_t spawn(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, args[0].c_str(), nullptr, nullptr, argv.data(), environ);
  if (rc != 0) throw RunError("cannot start " + args[0] + ": " + std::strerror(rc));
  return pid;
}

std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exit code " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("killed by signal ") + strsignal(WTERMSIG(status));
  return "status " + std::to_string(status);
}

std::string number(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

}  // namespace

int launch(const LaunchOptions& o) {
  Connection c = o.connection;
  if (c.config.empty()) c.config = shipped_loopback_config();
  if (c.config.empty()) throw ConfigError(SourceLoc{"launch", 0, 0}, "", "framework/dds/loopback.xml not found; pass --dds-config FILE");
  check_connection(c);
  const int n = static_cast<int>(o.robots.size());
  // Every child reads the same configuration; the participant index limit fits the process count.
  setenv("CYCLONEDDS_URI", ("file://" + fs::absolute(c.config).string()).c_str(), 1);
  setenv("GIBBSFLOCK_DDS_PARTICIPANTS", std::to_string(n + 1).c_str(), 1);

  auto command = [&](const std::string& sub) {
    std::vector<std::string> a{o.executable};
    a.insert(a.end(), o.common_args.begin(), o.common_args.end());
    a.push_back(sub);
    a.insert(a.end(), o.scene_args.begin(), o.scene_args.end());
    a.insert(a.end(), {"--domain", std::to_string(c.domain)});
    return a;
  };
  std::vector<std::string> sim_cmd = command("sim");
  sim_cmd.insert(sim_cmd.end(), {"--transport", "dds"});
  sim_cmd.insert(sim_cmd.end(), o.sim_args.begin(), o.sim_args.end());

  struct sigaction sa {};
  sa.sa_handler = forward;
  sigemptyset(&sa.sa_mask);
  struct sigaction old_int {}, old_term {};
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);
  auto restore = [&] {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
  };

  g_children.assign(static_cast<size_t>(n + 1), 0);
  std::vector<double> kill_at(static_cast<size_t>(n), -1.0);
  for (const auto& [name, t] : o.kills) {
    bool found = false;
    for (int i = 0; i < n; ++i)
      if (o.robots[static_cast<size_t>(i)] == name) {
        kill_at[static_cast<size_t>(i)] = t;
        found = true;
      }
    if (!found) throw ConfigError(SourceLoc{"--kill " + name, 0, 0}, "", "no such robot");
  }
  try {
    g_children[0] = spawn(sim_cmd);
    for (int i = 0; i < n; ++i) {
      std::vector<std::string> a = command("node");
      a.insert(a.end(), {"--robot", o.robots[static_cast<size_t>(i)], "--quiet"});
      a.insert(a.end(), o.node_args.begin(), o.node_args.end());
      if (kill_at[static_cast<size_t>(i)] >= 0) a.insert(a.end(), {"--die-at", number(kill_at[static_cast<size_t>(i)])});
      g_children[static_cast<size_t>(i + 1)] = spawn(a);
    }
  } catch (...) {
    forward(SIGTERM);
    for (pid_t p : g_children)
      if (p > 0) waitpid(p, nullptr, 0);
    restore();
    throw;
  }
  if (!o.quiet) std::cerr << "launch: simulator (pid " << g_children[0] << ") and " << n << " nodes on DDS domain " << c.domain << "\n";

  // Wait for the simulator; a node that ends on its own meanwhile is reported at once (the run goes on without it).
  int sim_status = 0;
  std::vector<int> status(static_cast<size_t>(n), 0);
  int remaining = n;
  auto reap_nodes = [&](bool report) {
    for (int i = 0; i < n; ++i) {
      pid_t& p = g_children[static_cast<size_t>(i + 1)];
      if (p <= 0) continue;
      int st = 0;
      if (waitpid(p, &st, WNOHANG) != p) continue;
      status[static_cast<size_t>(i)] = st;
      p = 0;
      --remaining;
      const bool planned = kill_at[static_cast<size_t>(i)] >= 0 && WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL;
      if (report && !planned && !(WIFEXITED(st) && WEXITSTATUS(st) == 0))
        std::cerr << "launch: warning: node " << o.robots[static_cast<size_t>(i)] << " ended early with " << describe_status(st)
                  << "; the simulator will brake its robot (or time out at the start)\n";
    }
  };
  for (;;) {
    const pid_t r = waitpid(g_children[0], &sim_status, WNOHANG);
    if (r == g_children[0]) break;
    if (r < 0 && errno != EINTR) break;
    reap_nodes(true);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  g_children[0] = 0;
  const bool sim_ok = WIFEXITED(sim_status) && WEXITSTATUS(sim_status) == 0;

  // The nodes exit on the simulator's last tick; a failed simulator takes them down.
  if (!sim_ok)
    for (size_t k = 1; k < g_children.size(); ++k)
      if (g_children[k] > 0) kill(g_children[k], SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  std::vector<uint8_t> early(static_cast<size_t>(n), 0);
  for (int i = 0; i < n; ++i) early[static_cast<size_t>(i)] = g_children[static_cast<size_t>(i + 1)] == 0;
  while (remaining > 0) {
    reap_nodes(false);
    if (remaining == 0) break;
    if (std::chrono::steady_clock::now() > deadline) {
      for (int i = 0; i < n; ++i) {
        pid_t& p = g_children[static_cast<size_t>(i + 1)];
        if (p <= 0) continue;
        std::cerr << "launch: node " << o.robots[static_cast<size_t>(i)] << " did not stop; killing it\n";
        kill(p, SIGKILL);
        waitpid(p, &status[static_cast<size_t>(i)], 0);
        p = 0;
      }
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  restore();
  for (int i = 0; i < n; ++i) {
    const int st = status[static_cast<size_t>(i)];
    const bool planned = kill_at[static_cast<size_t>(i)] >= 0 && WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL;
    if (planned) {
      if (!o.quiet) std::cerr << "launch: node " << o.robots[static_cast<size_t>(i)] << " was killed as asked (--kill)\n";
    } else if (sim_ok && !early[static_cast<size_t>(i)] && !(WIFEXITED(st) && WEXITSTATUS(st) == 0)) {
      std::cerr << "launch: warning: node " << o.robots[static_cast<size_t>(i)] << " ended with " << describe_status(st) << "\n";
    }
  }
  if (g_signal) return 128 + g_signal;
  if (WIFEXITED(sim_status)) return WEXITSTATUS(sim_status);
  std::cerr << "launch: the simulator ended with " << describe_status(sim_status) << "\n";
  return 4;
}

}  // namespace gibbsflock::dds
