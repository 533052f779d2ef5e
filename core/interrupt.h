#pragma once

namespace guidedrl {

// SIGINT/SIGTERM as a request to stop at the next safe point (long commands poll it and save
// their state); a second signal ends the process at once.
void install_interrupt_handlers();
bool interrupt_requested();
// The signal that asked to stop (0 when none), for messages.
int interrupt_signal();

}  // namespace guidedrl
