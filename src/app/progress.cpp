#include "deltacast/progress.h"

#include <unistd.h>

#include <cstdio>

namespace deltacast {

std::string progress_line(int done, int frames, double elapsed_s) {
  char line[160];
  if (done <= 0 || elapsed_s <= 0.0) {
    std::snprintf(line, sizeof line, "frame %d of %d, elapsed %.1f s", done, frames, elapsed_s);
    return line;
  }
  const double fps = static_cast<double>(done) / elapsed_s;
  const double eta_s = static_cast<double>(frames - done) / fps;
  std::snprintf(line, sizeof line, "frame %d of %d, elapsed %.1f s, %.2f fps, ETA %.1f s", done,
                frames, elapsed_s, fps, eta_s);
  return line;
}

bool stdout_is_terminal(bool launcher_relays_output) {
  if (::isatty(STDOUT_FILENO) != 1) return false;
  if (!launcher_relays_output) return true;
  const std::string fd = "/proc/" + std::to_string(::getppid()) + "/fd/1";
  char target[256];
  const ssize_t n = ::readlink(fd.c_str(), target, sizeof target - 1);
  if (n <= 0) return true;  // cannot tell: keep the rank's own answer
  const std::string path(target, static_cast<std::size_t>(n));
  return path.rfind("/dev/pts/", 0) == 0 || path.rfind("/dev/tty", 0) == 0 ||
         path == "/dev/console";
}

}  // namespace deltacast
