// util/files: atomic writes, reads with clear errors, and staged output folders.
#include "util/files.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "support/cli.hpp"
#include "util/error.hpp"

namespace vkslam::test {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;

// Every entry directly under `dir`, by file name, sorted.
std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

void put(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// The message of the vkslam::Error that `f` throws, or nothing if it throws none.
template <typename F>
std::optional<std::string> error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return std::string(e.what());
  }
  return std::nullopt;
}

// Whether the process can write into a folder that has no write permission (root can).
bool permissions_are_enforced(const fs::path& dir) {
  return ::access(dir.c_str(), W_OK) != 0;
}

TEST(Files, WriteFileAtomicWritesTheBytes) {
  const TempDir dir;
  const std::vector<std::uint8_t> bytes = {0, 1, 2, 0xff, '\n', 0x80, 0};
  util::write_file_atomic(dir / "blob.bin", bytes);
  const std::string got = slurp(dir / "blob.bin");
  ASSERT_EQ(got.size(), bytes.size());
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    EXPECT_EQ(static_cast<std::uint8_t>(got[i]), bytes[i]) << i;
  }
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"blob.bin"});
}

TEST(Files, WriteTextAtomicReplacesAndLeavesNoTemporary) {
  const TempDir dir;
  util::write_text_atomic(dir / "a.txt", "first version, longer than the second\n");
  util::write_text_atomic(dir / "a.txt", "second\n");
  EXPECT_EQ(slurp(dir / "a.txt"), "second\n");
  util::write_text_atomic(dir / "empty.txt", "");
  EXPECT_TRUE(fs::exists(dir / "empty.txt"));
  EXPECT_EQ(fs::file_size(dir / "empty.txt"), 0u);
  // Nothing named *.tmp.* is left beside the files.
  EXPECT_EQ(entries(dir.path()), (std::vector<std::string>{"a.txt", "empty.txt"}));
}

TEST(Files, WriteIntoAMissingFolderThrowsNamingThePath) {
  const TempDir dir;
  const fs::path path = dir / "no-such-folder" / "a.txt";
  const auto message = error_of([&] { util::write_text_atomic(path, "x"); });
  ASSERT_TRUE(message.has_value());
  EXPECT_THAT(*message, HasSubstr(path.string()));
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{});
}

TEST(Files, WriteIntoAnUnwritableFolderThrowsNamingThePath) {
  const TempDir dir;
  const fs::path locked = dir / "locked";
  fs::create_directory(locked);
  fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec);
  if (!permissions_are_enforced(locked)) {
    fs::permissions(locked, fs::perms::owner_all);
    // Running as root: use a folder nobody can write into instead.
    const fs::path path = "/proc/vkslam-files-test.txt";
    const auto message = error_of([&] { util::write_text_atomic(path, "x"); });
    ASSERT_TRUE(message.has_value());
    EXPECT_THAT(*message, HasSubstr(path.string()));
    return;
  }
  const fs::path path = locked / "a.txt";
  const auto message = error_of([&] { util::write_text_atomic(path, "x"); });
  fs::permissions(locked, fs::perms::owner_all);
  ASSERT_TRUE(message.has_value());
  EXPECT_THAT(*message, HasSubstr(path.string()));
  EXPECT_EQ(entries(locked), std::vector<std::string>{});
}

TEST(Files, WriteOverAFolderThrowsAndLeavesNoTemporary) {
  const TempDir dir;
  fs::create_directory(dir / "target");
  put(dir / "target" / "keep.txt", "keep");
  const auto message = error_of([&] { util::write_text_atomic(dir / "target", "x"); });
  ASSERT_TRUE(message.has_value());
  EXPECT_THAT(*message, HasSubstr((dir / "target").string()));
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"target"});
  EXPECT_EQ(slurp(dir / "target" / "keep.txt"), "keep");
}

TEST(Files, ReadFileReturnsTheBytes) {
  const TempDir dir;
  put(dir / "a.bin", std::string("ab\0c\n", 5));
  const std::vector<std::uint8_t> bytes = util::read_file(dir / "a.bin");
  EXPECT_EQ(bytes, (std::vector<std::uint8_t>{'a', 'b', 0, 'c', '\n'}));
  EXPECT_EQ(util::read_text(dir / "a.bin"), std::string("ab\0c\n", 5));
}

TEST(Files, ReadMissingFileThrowsNamingThePath) {
  const TempDir dir;
  const fs::path path = dir / "absent.txt";
  const auto message = error_of([&] { util::read_file(path); });
  ASSERT_TRUE(message.has_value());
  EXPECT_THAT(*message, HasSubstr(path.string()));
  EXPECT_THAT(*message, HasSubstr("no such file"));
  EXPECT_TRUE(error_of([&] { util::read_text(path); }).has_value());
}

TEST(Files, ReadAFolderThrowsNamingThePath) {
  const TempDir dir;
  const auto message = error_of([&] { util::read_file(dir.path()); });
  ASSERT_TRUE(message.has_value());
  EXPECT_THAT(*message, HasSubstr(dir.path().string()));
  EXPECT_THAT(*message, HasSubstr("folder"));
}

TEST(Files, StagedDirectoryCommitCreatesTheTarget) {
  const TempDir dir;
  const fs::path target = dir / "out";
  {
    util::StagedDirectory staged(target);
    EXPECT_EQ(staged.target(), target);
    EXPECT_NE(staged.path(), target);
    EXPECT_TRUE(fs::is_directory(staged.path()));
    EXPECT_FALSE(fs::exists(target));
    put(staged.path() / "result.txt", "new");
    staged.commit();
  }
  EXPECT_EQ(slurp(target / "result.txt"), "new");
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"out"});
}

TEST(Files, StagedDirectoryReplacesAnEarlierFolderOnlyOnCommit) {
  const TempDir dir;
  const fs::path target = dir / "out";
  fs::create_directory(target);
  put(target / "old.txt", "old");
  put(target / "shared.txt", "old shared");
  {
    util::StagedDirectory staged(target);
    put(staged.path() / "shared.txt", "new shared");
    put(staged.path() / "new.txt", "new");
    // Before commit the earlier result is intact.
    EXPECT_EQ(entries(target), (std::vector<std::string>{"old.txt", "shared.txt"}));
    EXPECT_EQ(slurp(target / "shared.txt"), "old shared");
    staged.commit();
  }
  // After commit the target is exactly the new folder: the earlier files are gone.
  EXPECT_EQ(entries(target), (std::vector<std::string>{"new.txt", "shared.txt"}));
  EXPECT_EQ(slurp(target / "shared.txt"), "new shared");
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"out"});
}

TEST(Files, StagedDirectoryWithoutCommitKeepsTheEarlierFolder) {
  const TempDir dir;
  const fs::path target = dir / "out";
  fs::create_directory(target);
  fs::create_directory(target / "sub");
  put(target / "old.txt", "old");
  put(target / "sub" / "deep.txt", "deep");
  fs::path staging;
  {
    util::StagedDirectory staged(target);
    staging = staged.path();
    put(staged.path() / "half-written.txt", "partial");
  }  // a failed run: no commit
  EXPECT_FALSE(fs::exists(staging));
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"out"});
  EXPECT_EQ(entries(target), (std::vector<std::string>{"old.txt", "sub"}));
  EXPECT_EQ(slurp(target / "old.txt"), "old");
  EXPECT_EQ(slurp(target / "sub" / "deep.txt"), "deep");
}

TEST(Files, StagedDirectoryWithoutCommitAndNoEarlierFolderLeavesNothing) {
  const TempDir dir;
  {
    util::StagedDirectory staged(dir / "out");
    put(staged.path() / "half-written.txt", "partial");
  }
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{});
}

TEST(Files, StagedDirectoryOnAFileThrowsNamingTheTarget) {
  const TempDir dir;
  const fs::path target = dir / "a-file";
  put(target, "not a folder");
  const auto message = error_of([&] { util::StagedDirectory staged(target); });
  ASSERT_TRUE(message.has_value());
  EXPECT_THAT(*message, HasSubstr(target.string()));
  EXPECT_EQ(slurp(target), "not a folder");
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"a-file"});
}

TEST(Files, StagedDirectoryUnderAFileThrowsNamingTheTarget) {
  const TempDir dir;
  put(dir / "a-file", "not a folder");
  const fs::path target = dir / "a-file" / "out";
  const auto message = error_of([&] { util::StagedDirectory staged(target); });
  ASSERT_TRUE(message.has_value());
  EXPECT_THAT(*message, HasSubstr(target.string()));
  EXPECT_EQ(slurp(dir / "a-file"), "not a folder");
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"a-file"});
}

TEST(Files, StagedDirectoryCreatesMissingParents) {
  const TempDir dir;
  const fs::path target = dir / "a" / "b" / "out";
  {
    util::StagedDirectory staged(target);
    put(staged.path() / "x.txt", "x");
    staged.commit();
  }
  EXPECT_EQ(slurp(target / "x.txt"), "x");
  EXPECT_EQ(entries(dir / "a" / "b"), std::vector<std::string>{"out"});
}

}  // namespace
}  // namespace vkslam::test
