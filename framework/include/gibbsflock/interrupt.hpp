// Honest ends on SIGINT/SIGTERM: the first signal asks every running run to
// stop after its current step (it flushes what it recorded and marks its
// folder interrupted); a second one ends the process at once with exit 130.
#pragma once

namespace gibbsflock {

void install_interrupt_handlers();
bool interrupt_requested();
// Forgets a request (a test, or a caller that handled it).
void clear_interrupt();

}  // namespace gibbsflock
