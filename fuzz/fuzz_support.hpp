#pragma once
// What the libFuzzer targets share: a scratch folder per process (in /dev/shm where there is one,
// so the folder readers' file traffic stays in memory), writing the input as the files a reader
// expects, and the one kind of failure a reader may report (vkslam::Error). Anything else that
// escapes a target is a finding: libFuzzer reports the uncaught exception as a crash.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace vkslam::fuzz {

inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path base = std::filesystem::is_directory("/dev/shm")
                                           ? "/dev/shm"
                                           : std::filesystem::temp_directory_path();
    std::filesystem::path d = base / ("vkslam-fuzz-" + std::to_string(::getpid()));
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline void write_bytes(const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// The input cut into files at lines of exactly "--8<--" (the separator's own newlines are
// dropped). Part i becomes names[i]; an empty part, or a part past the end, is no file at all,
// so the corpus covers absent files as well as present ones. At most names.size() parts are used.
inline constexpr std::string_view kSeparator = "\n--8<--\n";
inline std::vector<std::string_view> split_parts(std::string_view input, std::size_t most) {
  std::vector<std::string_view> parts;
  while (parts.size() + 1 < most) {
    const std::size_t cut = input.find(kSeparator);
    if (cut == std::string_view::npos)
      break;
    parts.push_back(input.substr(0, cut));
    input.remove_prefix(cut + kSeparator.size());
  }
  parts.push_back(input);
  return parts;
}

inline void write_parts(const std::filesystem::path& folder, std::string_view input,
                        const std::vector<std::string>& names) {
  const std::vector<std::string_view> parts = split_parts(input, names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::filesystem::path path = folder / names[i];
    if (i < parts.size() && !parts[i].empty()) {
      write_bytes(path, parts[i]);
    } else {
      std::filesystem::remove(path);
    }
  }
}

}  // namespace vkslam::fuzz
