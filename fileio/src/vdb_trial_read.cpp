// trialReadVdbFile (vdb_trial_read.h): fork, read in the child under limits, report
// through a pipe; a child that never starts (stuck from the fork) is tried once more.
#include "fileio/vdb_trial_read.h"

#include <openvdb/openvdb.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#if defined(__SANITIZE_ADDRESS__) || defined(FIELDVOL_ASAN)
#include <sanitizer/common_interface_defs.h>
#endif

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <chrono>
#include <cstring>
#include <new>
#include <stdexcept>
#include <string>

namespace fileio {

namespace {

#if defined(__SANITIZE_ADDRESS__) || defined(FIELDVOL_ASAN)
constexpr bool kLimitMemory = false;  // ASan reserves terabytes of address space
#else
constexpr bool kLimitMemory = true;
#endif

void writeAll(int fd, const std::string& s) {
  const char* p = s.data();
  size_t left = s.size();
  while (left > 0) {
    ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    p += n;
    left -= size_t(n);
  }
}

// The child: "S" as its first act, lines "G name" before each grid, "E message" on an
// exception.
[[noreturn]] void child(const std::string& path, int out, unsigned long long memLimit) {
  static const char kStarted[] = "S\n";  // no allocation before it: see trialReadVdbFile
  if (::write(out, kStarted, sizeof kStarted - 1) < 0) ::_exit(3);
  // A crash here must end this process and be seen by the parent as a signal, whatever
  // handlers the process installed (a host application's crash reporter, libFuzzer's,
  // a sanitizer's), and a sanitizer's report must not run the host's death callback
  // (libFuzzer's writes the parent's current input as a crash of its own).
  for (int sig : {SIGSEGV, SIGBUS, SIGABRT, SIGFPE, SIGILL, SIGTRAP})
    ::signal(sig, SIG_DFL);
#if defined(__SANITIZE_ADDRESS__) || defined(FIELDVOL_ASAN)
  __sanitizer_set_death_callback(nullptr);
#endif
  int devnull = ::open("/dev/null", O_WRONLY);  // OpenVDB's warnings: the parent prints them
  if (devnull >= 0) {
    ::dup2(devnull, 1);
    ::dup2(devnull, 2);
  }
  if (kLimitMemory && memLimit > 0) {
    rlimit rl{memLimit, memLimit};
    ::setrlimit(RLIMIT_AS, &rl);
  }
  try {
    openvdb::io::File file(path);
    file.setCopyMaxBytes(0);
    file.open();
    for (openvdb::io::File::NameIterator it = file.beginName(); it != file.endName(); ++it) {
      writeAll(out, "G " + it.gridName() + "\n");
      openvdb::GridBase::Ptr g = file.readGrid(it.gridName());
      g->baseTree().readNonresidentBuffers();
    }
    file.getMetadata();
    file.close();
  } catch (const std::bad_alloc&) {
    writeAll(out, "M\n");
    ::_exit(2);
  } catch (const std::exception& e) {
    std::string what = e.what();
    for (char& c : what)
      if (c == '\n') c = ' ';
    writeAll(out, "E " + what + "\n");
    ::_exit(1);
  }
  ::_exit(0);
}

std::string gib(unsigned long long b) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f GiB", double(b) / double(1ull << 30));
  return buf;
}

}  // namespace

void trialReadVdbFile(const std::string& path) {
  struct stat st {};
  double seconds = 10;
  if (::stat(path.c_str(), &st) == 0) seconds += double(st.st_size) / 20e6;  // 20 MB/s at worst
  // What a valid file can need: its values expand (compression, half floats, tiles
  // expanded to leaves do not happen on reading), but not by more than ~256x; a corrupt
  // length can ask for anything, and fails fast against this limit. The child's address
  // space also holds what this process has mapped already (counted from /proc).
  long pages = ::sysconf(_SC_PHYS_PAGES), pageSize = ::sysconf(_SC_PAGE_SIZE);
  unsigned long long ram = pages > 0 && pageSize > 0 ? (unsigned long long)pages * pageSize : 0;
  unsigned long long need = (1ull << 30) + 256ull * (unsigned long long)std::max<off_t>(st.st_size, 0);
  unsigned long long memLimit = ram ? std::min(ram / 4 * 3, need) : need;
  unsigned long long mapped = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r")) {
    unsigned long long vmPages = 0;
    if (std::fscanf(f, "%llu", &vmPages) == 1 && pageSize > 0) mapped = vmPages * pageSize;
    std::fclose(f);
  }

  // A child that never says "S" has not begun to read: it is stuck from the fork itself
  // (a lock another thread held at the fork: seen rarely under the sanitizers and heavy
  // load), not by the file. It is tried once more before anything is said.
  std::string report;
  bool timedOut = false, neverStarted = false;
  int status = 0;
  for (int attempt = 0; attempt < 2; ++attempt) {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) return;  // cannot sandbox: the real read still checks
    pid_t pid = ::fork();
    if (pid < 0) {
      ::close(fds[0]);
      ::close(fds[1]);
      return;
    }
    if (pid == 0) {
      ::close(fds[0]);
      child(path, fds[1], mapped + memLimit);
    }
    ::close(fds[1]);

    report.clear();
    timedOut = false;
    auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    for (;;) {
      auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) {
        timedOut = true;
        break;
      }
      pollfd p{fds[0], POLLIN, 0};
      int r = ::poll(&p, 1, int(std::min<long long>(left.count(), 1000)));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) continue;
      char buf[4096];
      ssize_t n = ::read(fds[0], buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;  // EOF: the child has exited (or closed the pipe)
      if (report.size() < (1u << 20)) report.append(buf, size_t(n));
    }
    ::close(fds[0]);
    if (timedOut) ::kill(pid, SIGKILL);
    status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    neverStarted = timedOut && report.rfind("S\n", 0) != 0;
    if (!neverStarted) break;  // it began: its verdict stands
  }
  if (neverStarted)
    throw std::runtime_error("'" + path + "': the trial read's child process did not start "
                             "within " + std::to_string(int(seconds)) + " s (twice)");

  std::string grid, message;
  bool outOfMemory = false;
  size_t at = 0;
  while (at < report.size()) {
    size_t end = report.find('\n', at);
    if (end == std::string::npos) end = report.size();
    std::string line = report.substr(at, end - at);
    if (line.rfind("G ", 0) == 0) grid = line.substr(2);
    else if (line.rfind("E ", 0) == 0) message = line.substr(2);
    else if (line == "M") outOfMemory = true;
    at = end + 1;
  }
  if (!timedOut && WIFEXITED(status) && WEXITSTATUS(status) == 0) return;

  std::string where = grid.empty() ? std::string("reading it") : "reading grid '" + grid + "'";
  std::string why;
  if (timedOut) {
    char s[32];
    std::snprintf(s, sizeof s, "%.0f", seconds);
    why = where + " took longer than " + s + " s";
  } else if (outOfMemory || (WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)) {
    why = where + " needs more than " + gib(memLimit) + " of memory";
  } else if (WIFSIGNALED(status)) {
    const char* name = sigabbrev_np(WTERMSIG(status));
    why = where + " crashed OpenVDB's reader (SIG" + std::string(name ? name : "?") + ")";
  } else if (!message.empty()) {
    if (message.size() > 300) message = message.substr(0, 300) + "...";
    why = where + ": " + message;
  } else {
    why = where + " failed";
  }
  throw std::runtime_error("'" + path + "': corrupt OpenVDB file: " + why);
}

}  // namespace fileio
