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

// SIGINT and SIGTERM forwarded to the children while it lives; the previous
// handlers restored when it ends.
class SignalForwarding {
 public:
  SignalForwarding() {
    struct sigaction sa {};
    sa.sa_handler = forward;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~SignalForwarding() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  SignalForwarding(const SignalForwarding&) = delete;
  SignalForwarding& operator=(const SignalForwarding&) = delete;

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

// The simulator (g_children[0]) and the nodes (g_children[1 + i]) of one launch.
class Launch {
 public:
  Launch(const LaunchOptions& o, const Connection& c) : o_(o), c_(c), n_(static_cast<int>(o.robots.size())) {
    kill_at_.assign(static_cast<size_t>(n_), -1.0);
    for (const auto& [name, t] : o.kills) {
      bool found = false;
      for (int i = 0; i < n_; ++i)
        if (o.robots[static_cast<size_t>(i)] == name) {
          kill_at_[static_cast<size_t>(i)] = t;
          found = true;
        }
      if (!found) throw ConfigError(SourceLoc{"--kill " + name, 0, 0}, "", "no such robot");
    }
    status_.assign(static_cast<size_t>(n_), 0);
    remaining_ = n_;
  }

  void start() {
    g_children.assign(static_cast<size_t>(n_ + 1), 0);
    try {
      std::vector<std::string> sim = command("sim");
      sim.insert(sim.end(), {"--transport", "dds"});
      sim.insert(sim.end(), o_.sim_args.begin(), o_.sim_args.end());
      g_children[0] = spawn(sim);
      for (int i = 0; i < n_; ++i) {
        std::vector<std::string> a = command("node");
        a.insert(a.end(), {"--robot", o_.robots[static_cast<size_t>(i)], "--quiet"});
        a.insert(a.end(), o_.node_args.begin(), o_.node_args.end());
        if (kill_at_[static_cast<size_t>(i)] >= 0) a.insert(a.end(), {"--die-at", number(kill_at_[static_cast<size_t>(i)])});
        g_children[static_cast<size_t>(i + 1)] = spawn(a);
      }
    } catch (...) {
      forward(SIGTERM);
      for (pid_t p : g_children)
        if (p > 0) waitpid(p, nullptr, 0);
      throw;
    }
    if (!o_.quiet)
      std::cerr << "launch: simulator (pid " << g_children[0] << ") and " << n_ << " nodes on DDS domain " << c_.domain
                << "\n";
  }

  // Waits for the simulator; a node that ends on its own meanwhile is reported
  // at once (the run goes on without it). Returns the simulator's status.
  int wait_simulator() {
    int sim_status = 0;
    for (;;) {
      const pid_t r = waitpid(g_children[0], &sim_status, WNOHANG);
      if (r == g_children[0]) break;
      if (r < 0 && errno != EINTR) break;
      reap_nodes(true);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    g_children[0] = 0;
    return sim_status;
  }

  // The nodes exit on the simulator's last tick; a failed simulator takes them
  // down. A node still there after 15 s is killed.
  void stop_nodes(bool sim_ok) {
    if (!sim_ok)
      for (size_t k = 1; k < g_children.size(); ++k)
        if (g_children[k] > 0) kill(g_children[k], SIGTERM);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
    early_.assign(static_cast<size_t>(n_), 0);
    for (int i = 0; i < n_; ++i) early_[static_cast<size_t>(i)] = g_children[static_cast<size_t>(i + 1)] == 0;
    while (remaining_ > 0) {
      reap_nodes(false);
      if (remaining_ == 0) break;
      if (std::chrono::steady_clock::now() > deadline) {
        for (int i = 0; i < n_; ++i) {
          pid_t& p = g_children[static_cast<size_t>(i + 1)];
          if (p <= 0) continue;
          std::cerr << "launch: node " << o_.robots[static_cast<size_t>(i)] << " did not stop; killing it\n";
          kill(p, SIGKILL);
          waitpid(p, &status_[static_cast<size_t>(i)], 0);
          p = 0;
        }
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

  // How each node ended, where that is news.
  void report_nodes(bool sim_ok) const {
    for (int i = 0; i < n_; ++i) {
      const int st = status_[static_cast<size_t>(i)];
      if (planned_kill(i, st)) {
        if (!o_.quiet) std::cerr << "launch: node " << o_.robots[static_cast<size_t>(i)] << " was killed as asked (--kill)\n";
      } else if (sim_ok && !early_[static_cast<size_t>(i)] && !(WIFEXITED(st) && WEXITSTATUS(st) == 0)) {
        std::cerr << "launch: warning: node " << o_.robots[static_cast<size_t>(i)] << " ended with " << describe_status(st)
                  << "\n";
      }
    }
  }

 private:
  std::vector<std::string> command(const std::string& sub) const {
    std::vector<std::string> a{o_.executable};
    a.insert(a.end(), o_.common_args.begin(), o_.common_args.end());
    a.push_back(sub);
    a.insert(a.end(), o_.scene_args.begin(), o_.scene_args.end());
    a.insert(a.end(), {"--domain", std::to_string(c_.domain)});
    return a;
  }

  bool planned_kill(int i, int st) const {
    return kill_at_[static_cast<size_t>(i)] >= 0 && WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL;
  }

  void reap_nodes(bool report) {
    for (int i = 0; i < n_; ++i) {
      pid_t& p = g_children[static_cast<size_t>(i + 1)];
      if (p <= 0) continue;
      int st = 0;
      if (waitpid(p, &st, WNOHANG) != p) continue;
      status_[static_cast<size_t>(i)] = st;
      p = 0;
      --remaining_;
      if (report && !planned_kill(i, st) && !(WIFEXITED(st) && WEXITSTATUS(st) == 0))
        std::cerr << "launch: warning: node " << o_.robots[static_cast<size_t>(i)] << " ended early with "
                  << describe_status(st) << "; the simulator will brake its robot (or time out at the start)\n";
    }
  }

  const LaunchOptions& o_;
  const Connection& c_;
  const int n_;
  std::vector<double> kill_at_;
  std::vector<int> status_;
  std::vector<uint8_t> early_;  // ended before the simulator did
  int remaining_ = 0;
};

}  // namespace

int launch(const LaunchOptions& o) {
  Connection c = o.connection;
  if (c.config.empty()) c.config = shipped_loopback_config();
  if (c.config.empty()) throw ConfigError(SourceLoc{"launch", 0, 0}, "", "framework/dds/loopback.xml not found; pass --dds-config FILE");
  check_connection(c);
  // Every child reads the same configuration; the participant index limit fits the process count.
  setenv("CYCLONEDDS_URI", ("file://" + fs::absolute(c.config).string()).c_str(), 1);
  setenv("GIBBSFLOCK_DDS_PARTICIPANTS", std::to_string(o.robots.size() + 1).c_str(), 1);
  Launch run(o, c);
  int sim_status = 0;
  bool sim_ok = false;
  {
    SignalForwarding forwarding;
    run.start();
    sim_status = run.wait_simulator();
    sim_ok = WIFEXITED(sim_status) && WEXITSTATUS(sim_status) == 0;
    run.stop_nodes(sim_ok);
  }
  run.report_nodes(sim_ok);
  if (g_signal) return 128 + g_signal;
  if (WIFEXITED(sim_status)) return WEXITSTATUS(sim_status);
  std::cerr << "launch: the simulator ended with " << describe_status(sim_status) << "\n";
  return 4;
}

}  // namespace gibbsflock::dds
