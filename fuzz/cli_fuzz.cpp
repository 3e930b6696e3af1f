// The vkslam command line: the input is an argument vector (arguments separated by NUL bytes),
// parsed by the CLI11 app main() builds, with the named subcommand's options and checks (only that
// subcommand is added, or all of them when the first argument is an option); no subcommand's
// action runs (they open devices and files). The last argument is also read as a
// comma-separated number list, as --camera, --init-pose, --up and --particles are.
#include <sstream>
#include <string>
#include <vector>

#include "cli/app.hpp"
#include "cli/number_list.hpp"
#include "fuzz_support.hpp"
#include "util/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> args = {"vkslam"};
  std::string current;
  for (std::size_t i = 0; i < size; ++i) {
    if (data[i] == 0) {
      args.push_back(current);
      current.clear();
    } else {
      current += static_cast<char>(data[i]);
    }
  }
  args.push_back(current);
  if (args.size() > 64)
    return 0;
  std::vector<char*> argv;
  for (std::string& a : args)
    argv.push_back(a.data());
  argv.push_back(nullptr);

  if (vkslam::cli::unknown_subcommand_message(args[1]).empty()) {
    vkslam::cli::CliApp cli = vkslam::cli::build_app(args[1]);
    try {
      cli.app->parse(static_cast<int>(args.size()), argv.data());
    } catch (const CLI::ParseError& e) {
      std::ostringstream out, err;  // what main() prints for it
      (void)cli.app->exit(e, out, err);
    } catch (const vkslam::Error&) {
    }
  }
  for (std::size_t count : {0, 3, 4}) {
    try {
      (void)vkslam::cli::parse_number_list(args.back(), count, "--option");
    } catch (const vkslam::Error&) {
    }
  }
  return 0;
}
