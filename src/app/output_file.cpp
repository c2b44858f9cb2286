#include "deltacast/output_file.h"

#include <fcntl.h>
#include <pthread.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <utility>

#include "deltacast/check.h"

namespace deltacast {

namespace {

// What the signal handler removes. A handler can only reach data that outlives every call, so
// this is the one piece of process-wide state in the program: fixed slots of plain characters
// guarded by lock-free atomics, which is all a handler may touch.
enum SlotState : int { kFree = 0, kFilling = 1, kFile = 2, kFolder = 3 };
constexpr int kSlots = 64;
constexpr std::size_t kPathBytes = 4096;
struct Slot {
  std::atomic<int> state{kFree};
  char path[kPathBytes];
};
Slot g_slots[kSlots];
static_assert(std::atomic<int>::is_always_lock_free);

int claim_slot(const std::string& path, SlotState kind) {
  DELTACAST_CHECK_LT(path.size(), kPathBytes);
  for (int i = 0; i < kSlots; ++i) {
    int expected = kFree;
    if (g_slots[i].state.compare_exchange_strong(expected, kFilling)) {
      std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
      g_slots[i].state.store(kind);
      return i;
    }
  }
  DELTACAST_CHECK(false && "more outputs open at once than the signal handler has slots for");
  return -1;
}

void release_slot(int slot) {
  if (slot >= 0) g_slots[slot].state.store(kFree);
}

extern "C" void remove_outputs_and_reraise(int signal_number) {
  for (Slot& s : g_slots) {
    if (s.state.load() == kFile) ::unlink(s.path);
  }
  for (Slot& s : g_slots) {
    if (s.state.load() == kFolder) ::rmdir(s.path);  // fails, harmlessly, unless empty
  }
  std::signal(signal_number, SIG_DFL);
  std::raise(signal_number);
}

std::string random_suffix() {
  static constexpr char kDigits[] = "0123456789abcdefghijklmnopqrstuvwxyz";
  std::random_device device;
  std::uint64_t bits = (static_cast<std::uint64_t>(device()) << 32) ^ device();
  std::string s;
  for (int i = 0; i < 12; ++i) {
    s += kDigits[bits % 36];
    bits /= 36;
  }
  return s;
}

[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw UserError("cannot write " + path + ": " + why);
}

}  // namespace

std::string temp_name_for(const std::string& path, const std::string& random) {
  const std::filesystem::path p(path);
  const std::string name = p.filename().string();
  std::string temp = ".";
  temp.append(name, 0, std::min<std::size_t>(name.size(), 200));
  temp.append(".tmp.");
  temp.append(random);
  return p.has_parent_path() ? (p.parent_path() / temp).string() : temp;
}

namespace {

// The folder an output is written in, as open() takes it.
std::string folder_of(const std::string& path) {
  const std::filesystem::path p(path);
  return p.has_parent_path() ? p.parent_path().string() : std::string(".");
}

}  // namespace

OutputFile::OutputFile(std::string path) : path_(std::move(path)) {
  if (path_.size() + 218 >= kPathBytes) fail(path_, "the path is too long");
  // An unnamed file in the target's folder: nothing to remove whatever ends the process.
  fd_ = ::open(folder_of(path_).c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0666);
  if (fd_ >= 0) return;
  const int error = errno;
  // A file system without unnamed files refuses with EOPNOTSUPP (older kernels: EISDIR); a
  // missing or unwritable folder is the user's to hear about.
  if (error != EOPNOTSUPP && error != EISDIR) fail(path_, std::strerror(error));
  open_named_temporary(O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC);
  if (fd_ < 0) fail(path_, "no free temporary name beside it");
}

void OutputFile::open_named_temporary(int flags) {
  // A name taken by anything (a planted link included) only makes us draw another.
  for (int attempt = 0; attempt < 16 && fd_ < 0; ++attempt) {
    temp_ = temp_name_for(path_, random_suffix());
    // Registered before it exists, so that no moment of its life escapes the signal handler.
    slot_ = claim_slot(temp_, kFile);
    fd_ = ::open(temp_.c_str(), flags, 0666);
    if (fd_ < 0) {
      const int error = errno;
      release_slot(slot_);
      slot_ = -1;
      if (error != EEXIST) fail(path_, std::strerror(error));
    }
  }
}

OutputFile::~OutputFile() {
  if (fd_ >= 0) ::close(fd_);
  if (slot_ >= 0) {
    ::unlink(temp_.c_str());
    release_slot(slot_);
  }
}

void OutputFile::write(std::span<const std::byte> bytes) {
  DELTACAST_CHECK_GE(fd_, 0);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ::ssize_t n = ::pwrite(fd_, bytes.data() + done, bytes.size() - done,
                                 static_cast<::off_t>(position_ + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail(path_, n < 0 ? std::strerror(errno) : "nothing was written");
    done += static_cast<std::size_t>(n);
  }
  position_ += done;
}

void OutputFile::write(const std::string& text) {
  write(std::as_bytes(std::span<const char>(text.data(), text.size())));
}

bool OutputFile::link_unnamed_file(const std::string& name) {
  // Through /proc/self/fd, which any user may do (AT_EMPTY_PATH on the descriptor itself needs
  // CAP_DAC_READ_SEARCH). linkat() never replaces a name.
  const std::string self = "/proc/self/fd/" + std::to_string(fd_);
  if (::linkat(AT_FDCWD, self.c_str(), AT_FDCWD, name.c_str(), AT_SYMLINK_FOLLOW) == 0) return true;
  if (errno != EEXIST) fail(path_, std::strerror(errno));
  return false;
}

void OutputFile::name_unnamed_file() {
  // A taken name (a planted link included) only makes us draw another.
  for (int attempt = 0; attempt < 16; ++attempt) {
    temp_ = temp_name_for(path_, random_suffix());
    slot_ = claim_slot(temp_, kFile);
    if (link_unnamed_file(temp_)) return;
    release_slot(std::exchange(slot_, -1));
  }
  fail(path_, "no free temporary name beside it");
}

void OutputFile::commit() {
  DELTACAST_CHECK_GE(fd_, 0);
  if (slot_ < 0) {
    // An unnamed file takes the target's name at once when nothing has it, so no temporary name
    // ever exists (a process killed while the file system is slow leaves nothing either);
    // otherwise it is named beside the target for the moment until rename() below.
    if (link_unnamed_file(path_)) {
      if (::close(std::exchange(fd_, -1)) != 0) {
        const int error = errno;
        ::unlink(path_.c_str());
        fail(path_, std::strerror(error));
      }
      return;
    }
    name_unnamed_file();
  }
  const int fd = std::exchange(fd_, -1);
  if (::close(fd) != 0) fail(path_, std::strerror(errno));
  // rename() would replace a link or a device node that appeared since the checks before the run.
  struct stat st {};
  if (::lstat(path_.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    fail(path_, "it is no longer a regular file, so it is left as it is");
  }
  if (::rename(temp_.c_str(), path_.c_str()) != 0) fail(path_, std::strerror(errno));
  release_slot(std::exchange(slot_, -1));
}

namespace {

sigset_t terminating_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}

}  // namespace

void block_terminating_signals() {
  const sigset_t set = terminating_signals();
  ::pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

void install_signal_cleanup() {
  struct sigaction action {};
  action.sa_handler = remove_outputs_and_reraise;
  sigemptyset(&action.sa_mask);
  for (int s : {SIGINT, SIGTERM}) ::sigaction(s, &action, nullptr);
  const sigset_t set = terminating_signals();
  ::pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
}

void register_created_folder(const std::string& path) {
  // A longer path cannot be made (ENAMETOOLONG), so there would be nothing to remove.
  if (path.size() < kPathBytes) (void)claim_slot(path, kFolder);
}

}  // namespace deltacast
