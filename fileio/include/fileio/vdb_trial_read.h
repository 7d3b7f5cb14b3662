// A trial read of a .vdb file in a child process, so that no file can crash, hang or
// exhaust the reading process. OpenVDB's reader trusts what a file declares: a flipped
// bit in a node mask, a compressed size or a type name can make it crash (SIGSEGV, or
// SIGABRT from an assertion), loop or allocate without bound, and no exception handler
// can catch that. The child reads every grid exactly as readVdbFile does (delay-loaded,
// then every leaf buffer), under a memory limit (RLIMIT_AS; in sanitizer builds, which
// reserve terabytes of address space, RLIMIT_DATA over what is mapped at the fork) and a
// CPU-time limit; the parent reads the file only when the child succeeded, so it runs
// the same code on the same bytes.
//
// The child is forked, not exec'd, so it starts with every lock as the parent's other
// threads held it at the fork. One held then (the sanitizers' allocator has no fork
// handler: seen under ASan with OpenVDB's and TBB's threads busy) is never released in
// the child, which then sleeps forever on it using no CPU. Such a child is told apart
// from a slow or looping one by its CPU time: one asleep without a tick of CPU for
// `stuckSeconds`, and with no child process of its own to wait for (a sanitizer's
// report waits for llvm-symbolizer), is stuck, killed and tried again; after `attempts`
// stuck children the file is read without the trial (as when fork fails), since a stuck
// child says nothing about the file. The time limit is CPU time (RLIMIT_CPU), so a busy
// machine does not turn a valid file into "took longer"; a wall-clock limit of ten times
// it stays as a backstop.
//
// Costs one more read of the file, its leaves read serially in the child: `vdbtools info`
// on a 300 KB file takes 0.05 s with it as without (not measured on large files).
// OpenVDB types: none here.
#pragma once
#include <functional>
#include <string>

namespace fileio {

struct TrialReadOptions {
  double cpuSeconds = 0;      // the child's CPU-time limit; 0: 10 s + 1 s per 20 MB of file
  double stuckSeconds = 1;    // asleep this long with no CPU tick: stuck (see above)
  int attempts = 3;           // stuck children before the file is read without the trial
  // Runs in the child before it reads, with the attempt number (0, 1, ...): tests make
  // a child stall or spin with it. Null in every real caller.
  std::function<void(int attempt)> inChild;
};

// What the trial did (for tests and diagnostics): how many children were stuck, and
// whether one of them read the whole file (false: read without the trial).
struct TrialReadOutcome {
  int stuckChildren = 0;
  bool checked = false;
};

// Throws std::runtime_error naming the file, and the grid being read when it failed:
// "'F': corrupt OpenVDB file: reading grid 'density' crashed OpenVDB's reader
// (SIGSEGV)", "... took longer than 10 s", "... needs more than 1.0 GiB of memory", or
// OpenVDB's own exception text after "reading grid 'density': ". Sanitizer builds: "...
// was stopped by the sanitizer (more than 1.0 GiB of memory, or a memory error it
// reports)" when their allocator refuses the limit.
TrialReadOutcome trialReadVdbFile(const std::string& path, const TrialReadOptions& options = {});

}  // namespace fileio
