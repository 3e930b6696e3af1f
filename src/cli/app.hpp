#pragma once
// The vkslam command line as one CLI11 app: every registered subcommand with its options, and the
// action each returns. main() parses argv with it and runs the parsed subcommand's action; the
// CLI fuzz target (fuzz/cli_fuzz.cpp) parses with it and runs nothing.
#include <CLI/CLI.hpp>
#include <functional>
#include <map>
#include <memory>
#include <string>

namespace vkslam::cli {

struct CliApp {
  std::unique_ptr<CLI::App> app;
  std::map<const CLI::App*, std::function<int()>> actions;
};

// With `only` naming a subcommand, just that one is added (the CLI fuzz target parses one
// subcommand's arguments without building the twenty others for every input).
CliApp build_app(const std::string& only = "");

// The one line for a first argument that is not a subcommand ("" when it is one, or an option).
std::string unknown_subcommand_message(const std::string& first_argument);

}  // namespace vkslam::cli
