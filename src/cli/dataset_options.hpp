#pragma once
// The options every command that runs over a dataset shares: --dataset, --format and --out.
#include <CLI/CLI.hpp>
#include <string>

namespace vkslam::cli {

void add_dataset_options(CLI::App& app, std::string& dataset, std::string& format,
                         std::string& out);

}  // namespace vkslam::cli
