#include "cli/app.hpp"

#include <algorithm>
#include <vector>

#include "cli/command.hpp"

namespace vkslam::cli {
namespace {
std::vector<Command>& registry() {
  static std::vector<Command> all;
  return all;
}

std::vector<Command> sorted_commands() {
  std::vector<Command> sorted = commands();
  std::sort(sorted.begin(), sorted.end(),
            [](const Command& a, const Command& b) { return a.name < b.name; });
  return sorted;
}
}  // namespace

const std::vector<Command>& commands() {
  return registry();
}

Registration::Registration(Command command) {
  registry().push_back(std::move(command));
}

CliApp build_app(const std::string& only) {
  CliApp cli;
  cli.app = std::make_unique<CLI::App>(
      "vkslam: published FPGA accelerators for SLAM re-expressed as Vulkan compute dataflow "
      "graphs.\nRuns on any Vulkan GPU, or on Mesa's lavapipe CPU driver.",
      "vkslam");
  CLI::App& app = *cli.app;
  app.require_subcommand(1);
  // One line naming the subcommand whose option was wrong (CLI11 reports from the root app).
  app.failure_message([](const CLI::App* root, const CLI::Error& e) {
    std::string who = "vkslam";
    for (const CLI::App* sub : root->get_subcommands()) {
      who += " " + sub->get_name();
    }
    return who + ": " + std::string(e.what()) + " (see --help)\n";
  });
  const std::vector<Command> sorted = sorted_commands();
  const bool one = std::any_of(sorted.begin(), sorted.end(),
                               [&](const Command& command) { return command.name == only; });
  for (const Command& command : sorted) {
    if (one && command.name != only) {
      continue;
    }
    CLI::App* sub = app.add_subcommand(command.name, command.description);
    cli.actions[sub] = command.setup(*sub);
  }
  return cli;
}

std::string unknown_subcommand_message(const std::string& first_argument) {
  const std::vector<Command> sorted = sorted_commands();
  if (first_argument.empty() || first_argument[0] == '-' ||
      std::any_of(sorted.begin(), sorted.end(),
                  [&](const Command& command) { return command.name == first_argument; })) {
    return "";
  }
  std::string names;
  for (const Command& command : sorted) {
    names += (names.empty() ? "" : ", ") + command.name;
  }
  return "vkslam: unknown subcommand '" + first_argument + "' (have " + names + "; see --help)";
}

}  // namespace vkslam::cli
