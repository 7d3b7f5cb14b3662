// trialReadVdbFile (vdb_trial_read.h): fork, read in the child under limits, report
// through a pipe; the parent watches the child's CPU time (and its own children) in /proc
// to tell a child stuck on a lock from the fork (tried again) from one at work.
#include "fileio/vdb_trial_read.h"

#include <openvdb/openvdb.h>

#include <dirent.h>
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
#include <cmath>
#include <cstdio>
#include <chrono>
#include <cstring>
#include <new>
#include <stdexcept>
#include <string>

namespace fileio {

namespace {

#if defined(__SANITIZE_ADDRESS__) || defined(FIELDVOL_ASAN)
constexpr bool kSanitizer = true;  // ASan reserves terabytes of address space: no RLIMIT_AS
#else
constexpr bool kSanitizer = false;
#endif

// What the child has mapped as data now (VmData, bytes), 0 when unknown.
unsigned long long dataMapped() {
  unsigned long long kb = 0;
  if (FILE* f = std::fopen("/proc/self/status", "r")) {
    char line[256];
    while (std::fgets(line, sizeof line, f))
      if (std::sscanf(line, "VmData: %llu kB", &kb) == 1) break;
    std::fclose(f);
  }
  return kb * 1024;
}

#if defined(__SANITIZE_ADDRESS__) || defined(FIELDVOL_ASAN)
int gReportFd = -1;  // the child's pipe, for the sanitizer's death callback
void sanitizerStopped() {
  static const char kLine[] = "Z\n";
  if (gReportFd >= 0 && ::write(gReportFd, kLine, sizeof kLine - 1) < 0) {
  }
}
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

// The child: lines "G name" before each grid, "E message" on an exception, "M" when out
// of memory, "Z" when a sanitizer ended it (its allocator refused the memory limit, or
// it found a memory error). memLimit bounds the address space; budget is what the read
// may add to it (sanitizer builds bound the data mappings by it instead).
[[noreturn]] void child(const std::string& path, int out, unsigned long long memLimit,
                        unsigned long long budget, double cpuSeconds,
                        const TrialReadOptions& options, int attempt) {
  // A crash here must end this process and be seen by the parent as a signal, whatever
  // handlers the process installed (a host application's crash reporter, libFuzzer's,
  // a sanitizer's), and a sanitizer's report must not run the host's death callback
  // (libFuzzer's writes the parent's current input as a crash of its own).
  for (int sig : {SIGSEGV, SIGBUS, SIGABRT, SIGFPE, SIGILL, SIGTRAP, SIGXCPU})
    ::signal(sig, SIG_DFL);
#if defined(__SANITIZE_ADDRESS__) || defined(FIELDVOL_ASAN)
  gReportFd = out;
  __sanitizer_set_death_callback(sanitizerStopped);
#endif
  int devnull = ::open("/dev/null", O_WRONLY);  // OpenVDB's warnings: the parent prints them
  if (devnull >= 0) {
    ::dup2(devnull, 1);
    ::dup2(devnull, 2);
  }
  rlimit core{0, 0};  // a crash or SIGXCPU here is a verdict, not a core file
  ::setrlimit(RLIMIT_CORE, &core);
  rlim_t cpu = rlim_t(std::ceil(cpuSeconds));
  rlimit cpuLimit{cpu, cpu + 1};  // SIGXCPU at the soft limit, SIGKILL a second later
  ::setrlimit(RLIMIT_CPU, &cpuLimit);
  if (!kSanitizer && memLimit > 0) {
    rlimit rl{memLimit, memLimit};
    ::setrlimit(RLIMIT_AS, &rl);
  } else if (kSanitizer && budget > 0) {
    // The sanitizer's heap grows by private mappings, which RLIMIT_DATA counts: without
    // it a corrupt length had the child allocate 9 GB for a minute (a fuzzer timeout).
    const unsigned long long now = dataMapped();
    if (now > 0) {
      rlimit rd{now + budget, now + budget};
      ::setrlimit(RLIMIT_DATA, &rd);
    }
  }
  try {
    if (options.inChild) options.inChild(attempt);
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

// The child's state letter and CPU time in clock ticks, from /proc/PID/stat; false when
// it cannot be read (then the child is never called stuck).
bool childCpu(pid_t pid, char& state, unsigned long long& ticks) {
  char name[64];
  std::snprintf(name, sizeof name, "/proc/%d/stat", int(pid));
  FILE* f = std::fopen(name, "r");
  if (!f) return false;
  char buf[1024];
  size_t n = std::fread(buf, 1, sizeof buf - 1, f);
  std::fclose(f);
  buf[n] = 0;
  const char* p = std::strrchr(buf, ')');  // the command name may hold spaces and ')'
  if (!p) return false;
  unsigned long long utime = 0, stime = 0;
  // after ")": state (field 3), then fields 4..13, utime (14), stime (15)
  if (std::sscanf(p + 1, " %c %*d %*d %*d %*d %*d %*u %*u %*u %*u %*u %llu %llu", &state, &utime,
                  &stime) != 3)
    return false;
  ticks = utime + stime;
  return true;
}

// Whether the child has children of its own (any of its threads'): one waiting for them
// is at work, not stuck. A sanitizer that found an error forks llvm-symbolizer for its
// report and waits for it, asleep, for a second or more on a busy machine (seen: all 3
// children taken for stuck, and the corrupt file then read in this process).
bool hasChildren(pid_t pid) {
  char dir[64];
  std::snprintf(dir, sizeof dir, "/proc/%d/task", int(pid));
  DIR* d = ::opendir(dir);
  if (!d) return false;
  bool any = false;
  while (dirent* e = ::readdir(d)) {
    if (e->d_name[0] == '.') continue;
    std::string name = std::string(dir) + "/" + e->d_name + "/children";
    if (FILE* f = std::fopen(name.c_str(), "r")) {
      int c = std::fgetc(f);
      std::fclose(f);
      if (c != EOF && c != ' ' && c != '\n') any = true;
    }
    if (any) break;
  }
  ::closedir(d);
  return any;
}

std::string gib(unsigned long long b) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f GiB", double(b) / double(1ull << 30));
  return buf;
}

}  // namespace

TrialReadOutcome trialReadVdbFile(const std::string& path, const TrialReadOptions& options) {
  TrialReadOutcome outcome;
  struct stat st {};
  ::stat(path.c_str(), &st);  // st_size stays 0 when it fails
  const double seconds = options.cpuSeconds > 0 ? options.cpuSeconds
                                                : 10 + double(st.st_size) / 20e6;  // 20 MB/s at worst
  const double wallSeconds = 10 * seconds;  // the backstop: a child that neither works nor sleeps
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

  std::string report;
  bool timedOut = false;
  int status = 0;
  for (int attempt = 0;; ++attempt) {
    if (attempt >= std::max(1, options.attempts)) return outcome;  // only stuck children: see the header
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) return outcome;  // cannot sandbox: the real read still checks
    pid_t pid = ::fork();
    if (pid < 0) {
      ::close(fds[0]);
      ::close(fds[1]);
      return outcome;
    }
    if (pid == 0) {
      ::close(fds[0]);
      child(path, fds[1], mapped + memLimit, memLimit, seconds, options, attempt);
    }
    ::close(fds[1]);

    report.clear();
    timedOut = false;
    bool stuck = false;
    using clock = std::chrono::steady_clock;
    const auto start = clock::now();
    auto lastProgress = start;  // the last time the child was seen working or not asleep
    unsigned long long lastTicks = ~0ull;
    for (;;) {
      const auto now = clock::now();
      if (now - start > std::chrono::duration<double>(wallSeconds)) {
        timedOut = true;
        break;
      }
      char state = 0;
      unsigned long long ticks = 0;
      if (!childCpu(pid, state, ticks) || state != 'S' || ticks != lastTicks || hasChildren(pid))
        lastProgress = now;
      lastTicks = ticks;
      if (now - lastProgress > std::chrono::duration<double>(options.stuckSeconds)) {
        stuck = true;
        break;
      }
      pollfd p{fds[0], POLLIN, 0};
      int r = ::poll(&p, 1, 100);
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) continue;
      char buf[4096];
      ssize_t n = ::read(fds[0], buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;  // EOF: the child has exited (or closed the pipe)
      if (report.size() < (1u << 20)) report.append(buf, size_t(n));
      lastProgress = clock::now();
    }
    ::close(fds[0]);
    if (timedOut || stuck) ::kill(pid, SIGKILL);
    status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (!stuck) break;  // it worked: its verdict stands
    ++outcome.stuckChildren;
  }

  std::string grid, message;
  bool outOfMemory = false, sanitizerStop = false;
  size_t at = 0;
  while (at < report.size()) {
    size_t end = report.find('\n', at);
    if (end == std::string::npos) end = report.size();
    std::string line = report.substr(at, end - at);
    if (line.rfind("G ", 0) == 0) grid = line.substr(2);
    else if (line.rfind("E ", 0) == 0) message = line.substr(2);
    else if (line == "M") outOfMemory = true;
    else if (line == "Z") sanitizerStop = true;
    at = end + 1;
  }
  if (!timedOut && WIFEXITED(status) && WEXITSTATUS(status) == 0) {
    outcome.checked = true;
    return outcome;
  }

  std::string where = grid.empty() ? std::string("reading it") : "reading grid '" + grid + "'";
  std::string why;
  const bool overCpu = WIFSIGNALED(status) && WTERMSIG(status) == SIGXCPU;
  if (timedOut || overCpu) {
    char s[32];
    std::snprintf(s, sizeof s, "%.0f", timedOut ? wallSeconds : seconds);
    why = where + " took longer than " + s + (timedOut ? " s" : " s of CPU time");
  } else if (outOfMemory || (WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)) {
    why = where + " needs more than " + gib(memLimit) + " of memory";
  } else if (sanitizerStop) {
    why = where + " was stopped by the sanitizer (more than " + gib(memLimit) +
          " of memory, or a memory error it reports)";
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
