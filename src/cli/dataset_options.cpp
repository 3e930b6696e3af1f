#include "cli/dataset_options.hpp"

namespace vkslam::cli {

void add_dataset_options(CLI::App& app, std::string& dataset, std::string& format,
                         std::string& out) {
  app.add_option("--dataset", dataset, "TUM RGB-D folder, ICL-NUIM folder or SLAMBench .raw")
      ->required();
  app.add_option("--format", format, "Dataset format")
      ->check(CLI::IsMember({"auto", "tum", "iclnuim", "raw"}))
      ->capture_default_str();
  app.add_option("--out", out, "Output folder (replaced only when complete)")->required();
}

}  // namespace vkslam::cli
