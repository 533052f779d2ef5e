#include "core/interrupt.h"

#include <csignal>
#include <cstdlib>

namespace guidedrl {

namespace {

volatile std::sig_atomic_t requested_signal = 0;

void on_signal(int signal) {
  if (requested_signal != 0) std::_Exit(128 + signal);
  requested_signal = signal;
}

}  // namespace

void install_interrupt_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

bool interrupt_requested() { return requested_signal != 0; }

int interrupt_signal() { return requested_signal; }

}  // namespace guidedrl
