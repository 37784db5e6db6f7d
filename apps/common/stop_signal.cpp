#include "stop_signal.hpp"

#include <csignal>

#include "tensor/error.hpp"

namespace dg {

namespace {
// A signal handler may only touch lock-free atomics / sig_atomic_t, hence this one global.
volatile std::sig_atomic_t g_signal = 0;
struct sigaction g_previous_int, g_previous_term;
bool g_installed = false;

extern "C" void on_stop_signal(int sig) {
  g_signal = sig;
  // The next signal gets the default action (terminate).
  std::signal(sig, SIG_DFL);
}

void install(struct sigaction* previous_int, struct sigaction* previous_term) {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, previous_int);
  sigaction(SIGTERM, &sa, previous_term);
}
}  // namespace

StopSignal::StopSignal() {
  DG_CHECK(!g_installed, "only one StopSignal may be active at a time");
  g_signal = 0;
  install(&g_previous_int, &g_previous_term);
  g_installed = true;
}

StopSignal::~StopSignal() {
  sigaction(SIGINT, &g_previous_int, nullptr);
  sigaction(SIGTERM, &g_previous_term, nullptr);
  g_installed = false;
}

bool StopSignal::requested() const { return g_signal != 0; }
int StopSignal::signal_number() const { return static_cast<int>(g_signal); }
void StopSignal::reset() {
  g_signal = 0;
  install(nullptr, nullptr);
}

}  // namespace dg
