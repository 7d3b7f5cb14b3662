// The launcher's environment (mpi_launch.h).
#include "cli/mpi_launch.h"

#include <cstdlib>

namespace cli {

namespace {

const char* firstSet(const char* const* names) {
  for (; *names; ++names)
    if (const char* v = std::getenv(*names); v && *v) return v;
  return nullptr;
}

}  // namespace

bool launchedByMpirun() {
  static const char* const kNames[] = {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE",
                                       "PMI_RANK", nullptr};
  return firstSet(kNames) != nullptr;
}

int launchedRank() {
  static const char* const kNames[] = {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK", nullptr};
  const char* v = firstSet(kNames);
  return v ? std::atoi(v) : 0;
}

}  // namespace cli
