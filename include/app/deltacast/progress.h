// Feedback on long runs: the progress line rank 0 keeps rewriting on a terminal.
#pragma once

#include <string>

namespace deltacast {

// "frame 3 of 10, elapsed 1.2 s, 2.50 fps, ETA 2.8 s" after `done` of `frames` frames took
// `elapsed_s` seconds of wall time (fps and ETA from the mean so far; none before a frame is done).
std::string progress_line(int done, int frames, double elapsed_s);

// True when standard output is a terminal (isatty), where a line can be rewritten with '\r'. When
// the launcher relays it (Communicator::launcher_relays_output), the rank's own is always a
// pseudo-terminal, so the answer is whether the launcher (the parent process) writes to one.
bool stdout_is_terminal(bool launcher_relays_output);

}  // namespace deltacast
