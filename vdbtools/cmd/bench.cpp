// vdbtools bench SCENE.cvg --out DIR: the speed-against-error report (libvdbtools'
// bench.h); the option values parsed by cliutil.
#include "command.h"

#include "cli/cli_args.h"
#include "vdbtools/bench.h"

#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

namespace vdbtools::cmd {

Command addBench(CLI::App& app) {
  struct Args {
    std::string scene, out, res = "128x128", resList, stepList;
    std::vector<std::string> sets;
    vdbtools::BenchOptions bo;
  };
  auto a = std::make_shared<Args>();
  auto* bench = app.add_subcommand(
      "bench", "The speed-against-error report: a converged reference (direct path, step "
               "Delta/8, 16 spp), the direct path at steps Delta/2..4 Delta and the indirect "
               "path at grid resolutions x steps; writes DIR/report.csv, DIR/report.md and "
               "DIR/error-vs-time.png (needs gnuplot)");
  bench->add_option("scene", a->scene, "Scene file (.cvg)")->required();
  bench->add_option("--out", a->out, "Output directory (created if missing)")->required();
  bench->add_option("--res", a->res, "Image size WxH")->capture_default_str();
  bench->add_option("--spp", a->bo.spp, "Samples per pixel of the measured renders")->capture_default_str();
  bench->add_option("--reference-spp", a->bo.referenceSpp, "Samples per pixel of the reference")->capture_default_str();
  bench->add_option("--resolutions", a->resList, "Grid resolutions of the indirect path, comma-separated (default 64,128,256)");
  bench->add_option("--steps", a->stepList, "Direct-path steps in units of Delta, comma-separated (default 0.5,1,2,4)");
  bench->add_option("--threads", a->bo.threads, "Worker threads (default: all cores)");
  bench->add_option("--set", a->sets, "Override a scene param: name=value (repeatable)");
  return {bench, [a] {
            vdbtools::BenchOptions& bo = a->bo;
            const cli::Size size = cli::parseSize("--res", a->res, 8192);
            bo.width = size.width;
            bo.height = size.height;
            if (!a->resList.empty()) {
              bo.resolutions.clear();
              for (double d : cli::parsePositiveList("--resolutions", a->resList)) {
                if (d != std::floor(d) || d > 4096)
                  throw std::runtime_error("--resolutions: expected integers up to 4096");
                bo.resolutions.push_back(int(d));
              }
            }
            if (!a->stepList.empty()) bo.directSteps = cli::parsePositiveList("--steps", a->stepList);
            bo.scenePath = a->scene;
            bo.outDir = a->out;
            bo.sets = a->sets;
            bo.log = [](const std::string& s) { std::fprintf(stderr, "bench: %s\n", s.c_str()); };
            vdbtools::BenchResult r = vdbtools::runBench(bo);
            const char* out = a->out.c_str();
            std::fprintf(stderr, "bench: wrote %s/report.csv and %s/report.md\n", out, out);
            if (r.plotted)
              std::fprintf(stderr, "bench: wrote %s/error-vs-time.png\n", out);
            else
              std::fprintf(stderr, "vdbtools: warning: %s\n", r.plotMessage.c_str());
            return 0;
          }};
}

}  // namespace vdbtools::cmd
