// vdbtools diff A.vdb B.vdb: per-grid error statistics of two grid files (libvdbtools'
// grid_diff.h), exit 3 over --tolerance.
#include "command.h"

#include "vdbtools/grid_diff.h"

#include <cstdio>
#include <iostream>
#include <memory>
#include <vector>

namespace vdbtools::cmd {

Command addDiff(CLI::App& app) {
  struct Args {
    std::string a, b, grid;
    double tolerance = -1;
  };
  auto a = std::make_shared<Args>();
  auto* diff = app.add_subcommand(
      "diff", "Per-grid error statistics (max, mean, RMS of |a - b|) of two .vdb files over "
              "the union of the active regions; grids matched by name (float and vec3s); B "
              "resampled trilinearly when the transforms differ. Exit 3 when any RMS exceeds "
              "--tolerance (or a grid is in only one file, or the types differ)");
  diff->add_option("a", a->a, "First .vdb file")->required();
  diff->add_option("b", a->b, "Second .vdb file")->required();
  diff->add_option("--grid", a->grid, "Compare only this grid");
  diff->add_option("--tolerance", a->tolerance, "Fail (exit 3) when a grid's RMS exceeds this");
  return {diff, [a] {
            vdbtools::GridDiffReport r = vdbtools::diffVdbFiles(a->a, a->b, a->grid);
            std::cout << vdbtools::formatGridDiff(r);
            if (a->tolerance >= 0) {
              std::vector<std::string> bad = vdbtools::gridsOverTolerance(r, a->tolerance);
              if (!bad.empty()) {
                std::string list;
                for (const auto& n : bad) list += (list.empty() ? "" : ", ") + ("'" + n + "'");
                std::fprintf(stderr,
                             "vdbtools: grid(s) %s exceed the tolerance %.6g (RMS, or missing "
                             "/ different type / non-finite)\n",
                             list.c_str(), a->tolerance);
                return 3;
              }
            }
            return 0;
          }};
}

}  // namespace vdbtools::cmd
