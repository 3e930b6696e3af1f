#pragma once
// Runs the built vkslam executable as a user would, capturing exit code, stdout and stderr, and
// the small file and text helpers the CLI and run tests share.
#include <filesystem>
#include <string>
#include <vector>

namespace vkslam::test {

struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// Runs build/bin/vkslam with `args` (each shell-quoted). `env` entries are "NAME=value" prefixes.
CommandResult run_vkslam(const std::vector<std::string>& args,
                         const std::vector<std::string>& env = {});

// What a validation message starts with on stderr (tests/support/vulkan.hpp's messenger).
inline constexpr const char* kValidation = "[vulkan validation]";

// The whole of a file (empty when it cannot be read) and a file written with exactly `text`.
std::string slurp(const std::filesystem::path& path);
void spit(const std::filesystem::path& path, const std::string& text);
// Lines without their newlines; non_empty_lines drops the empty ones. join_lines ends each in one.
std::vector<std::string> lines_of(const std::string& text);
std::vector<std::string> non_empty_lines(const std::string& text);
std::string join_lines(const std::vector<std::string>& lines);
// The fields of one line (a CSV row, a TUM trajectory line), empty fields kept.
std::vector<std::string> split(const std::string& line, char separator);

// Exactly one line on stderr, ending in a newline and naming `what`, exit code 2, nothing on
// stdout, no validation message and no internal error.
void expect_one_line_error(const CommandResult& r, const std::string& what);

// A fresh empty folder under the system temporary folder, removed when the object goes away.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace vkslam::test
