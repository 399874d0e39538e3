#include "gibbsflock/interrupt.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>

namespace gibbsflock {

namespace {
std::atomic<int> g_signals{0};
static_assert(std::atomic<int>::is_always_lock_free, "the handler may only touch a lock-free atomic");

extern "C" void on_signal(int) {
  if (g_signals.fetch_add(1) >= 1) _exit(130);  // the second signal: at once
}
}  // namespace

void install_interrupt_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool interrupt_requested() { return g_signals.load() > 0; }
void clear_interrupt() { g_signals.store(0); }

}  // namespace gibbsflock
