// The parts vdbtools' subcommands share (command.h): the OUT / -o,--output pair.
#include "command.h"

#include <memory>

namespace vdbtools::cmd {

void addOutput(CLI::App* sub, std::string& out, const std::string& description) {
  auto positional = std::make_shared<std::string>(), option = std::make_shared<std::string>();
  sub->add_option("out", *positional, description + " (or -o OUT)");
  sub->add_option("-o,--output", *option, description);
  sub->callback([positional, option, &out] {
    if (!positional->empty() && !option->empty() && *positional != *option)
      throw CLI::ValidationError("-o,--output", "'" + *option + "' and the positional OUT '" +
                                                    *positional + "' differ: give the output once");
    out = option->empty() ? *positional : *option;
    if (out.empty()) throw CLI::RequiredError("out (or -o,--output)");
  });
}

}  // namespace vdbtools::cmd
