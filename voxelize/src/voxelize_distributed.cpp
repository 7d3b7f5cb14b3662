// The voxelisation over MPI ranks (voxel/voxelize_distributed.h).
#include "voxel/voxelize_distributed.h"

#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>

namespace voxel {

namespace {

double peakMiB() {
  struct rusage ru {};
  ::getrusage(RUSAGE_SELF, &ru);
  return double(ru.ru_maxrss) / 1024.0;  // KiB on Linux
}

}  // namespace

DistributedStats runVoxelizeDistributed(cli::MpiSession& session,
                                        const std::function<field::Scene()>& loadScene,
                                        const VoxelizeSettings& settings,
                                        const std::string& outPath) {
  DistributedStats out;
  std::unique_ptr<field::Scene> scene;
  session.step([&] {
          if (settings.byTolerance)
            throw VoxelizeError("--tolerance is not supported under mpirun (give --res)");
          if (settings.options.partCount)
            throw VoxelizeError("--brick is for runs without MPI; under mpirun each rank is a part");
          scene = std::make_unique<field::Scene>(loadScene());
          if (session.root()) checkMergeOutput(*scene, outPath);
        });
  Options opt = settings.options;
  opt.partIndex = session.rank();
  opt.partCount = session.size();
  opt.progress = nullptr;
  std::string bytes;
  Stats st;
  double seconds = 0;  // this rank's build, not the wait for the others
  session.step([&] {
    const auto t0 = std::chrono::steady_clock::now();
    bytes = voxelizePartToBytes(*scene, opt, &st);
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  });
  char line[200];
  std::snprintf(line, sizeof line, "rank %d: %.3f s, %llu active voxels, %zu byte(s) sent, peak memory %.0f MiB",
                session.rank(), seconds, (unsigned long long)st.activeVoxels, bytes.size(), peakMiB());
  std::vector<std::string> lines = session.gather(line);
  std::vector<std::string> parts = session.gather(bytes);
  bytes.clear();
  bytes.shrink_to_fit();
  session.step([&] {
    if (!session.root()) return;
    out.ranks = std::move(lines);
    std::vector<std::string> labels;
    for (int r = 0; r < session.size(); ++r) labels.push_back("rank " + std::to_string(r));
    out.merge = mergePartBytes(parts, labels, outPath);
  });
  return out;
}

}  // namespace voxel
