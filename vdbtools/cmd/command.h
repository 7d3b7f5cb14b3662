// A vdbtools subcommand: each file in vdbtools/cmd adds its CLI11 subcommand to the app
// and returns how to run it; main.cpp assembles them and reports errors.
#pragma once
#include <CLI/CLI.hpp>

#include <functional>
#include <string>

namespace vdbtools::cmd {

struct Command {
  CLI::App* sub = nullptr;
  std::function<int()> run;  // after a successful parse; the exit status (throws on errors)
};

Command addInfo(CLI::App& app);
Command addCompare(CLI::App& app);
Command addDiff(CLI::App& app);
Command addBench(CLI::App& app);
Command addConvert(CLI::App& app);
Command addImport(CLI::App& app);
Command addMerge(CLI::App& app);

// The output file of a subcommand that writes one, as every tool takes it: -o,--output
// OUT, or (kept for the existing command lines) a positional OUT after the input. Both
// given and different, or neither, is a parse error. `out` is the chosen path.
void addOutput(CLI::App* sub, std::string& out, const std::string& description);

}  // namespace vdbtools::cmd
