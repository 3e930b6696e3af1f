// `vkslam devices` run as a user would: the list, --json, device selection and no driver.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli.hpp"

namespace vkslam::test {
namespace {

using testing::HasSubstr;
using testing::Not;

const std::vector<std::string> kNoDriver = {"VK_DRIVER_FILES=/nonexistent.json",
                                            "VK_ICD_FILENAMES=/nonexistent.json"};

int line_count(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

void expect_one_line(const std::string& err) {
  EXPECT_EQ(line_count(err), 1) << err;
  EXPECT_TRUE(!err.empty() && err.back() == '\n') << err;
}

nlohmann::json devices_json(const std::vector<std::string>& env = {}) {
  const CommandResult r = run_vkslam({"devices", "--json"}, env);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, Not(HasSubstr(kValidation)));
  return nlohmann::json::parse(r.out);
}

// The entries of a devices --json array whose "chosen" is true.
std::vector<nlohmann::json> chosen(const nlohmann::json& list) {
  std::vector<nlohmann::json> out;
  for (const nlohmann::json& d : list) {
    if (d.at("chosen").get<bool>()) {
      out.push_back(d);
    }
  }
  return out;
}

TEST(DevicesCli, ListsAtLeastOneDeviceAndMarksTheChosenOne) {
  const CommandResult r = run_vkslam({"devices"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, Not(HasSubstr(kValidation)));
  EXPECT_EQ(r.err, "");
  // Device lines look like "* 0: name" (chosen) or "  1: name".
  std::istringstream in(r.out);
  int devices = 0, marked = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.size() > 4 && (line[0] == '*' || line[0] == ' ') && line[1] == ' ' &&
        std::isdigit(static_cast<unsigned char>(line[2])) && line.find(": ") != std::string::npos) {
      ++devices;
      marked += line[0] == '*';
    }
  }
  EXPECT_GE(devices, 1) << r.out;
  EXPECT_EQ(marked, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("VKSLAM_DEVICE"));
}

TEST(DevicesCli, JsonParsesWithExactlyOneChosenDevice) {
  const nlohmann::json list = devices_json();
  ASSERT_TRUE(list.is_array());
  ASSERT_GE(list.size(), 1u);
  for (std::size_t i = 0; i < list.size(); ++i) {
    const nlohmann::json& d = list[i];
    EXPECT_EQ(d.at("index").get<std::size_t>(), i);
    EXPECT_FALSE(d.at("name").get<std::string>().empty());
    EXPECT_FALSE(d.at("type").get<std::string>().empty());
    EXPECT_TRUE(d.at("usable").is_boolean());
    EXPECT_TRUE(d.at("chosen").is_boolean());
    EXPECT_GT(d.at("shared_memory_bytes").get<std::uint64_t>(), 0u);
  }
  const std::vector<nlohmann::json> picked = chosen(list);
  ASSERT_EQ(picked.size(), 1u) << list.dump(2);
  EXPECT_TRUE(picked[0].at("usable").get<bool>());
}

TEST(DevicesCli, TextAndJsonAgreeOnTheChosenDevice) {
  const nlohmann::json list = devices_json();
  const std::vector<nlohmann::json> picked = chosen(list);
  ASSERT_EQ(picked.size(), 1u);
  const CommandResult r = run_vkslam({"devices"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string line = "* " + std::to_string(picked[0].at("index").get<int>()) + ": " +
                           picked[0].at("name").get<std::string>() + "\n";
  EXPECT_THAT(r.out, HasSubstr(line));
}

TEST(DevicesCli, SelectorByIndexAndByNameChoosesThatDevice) {
  const nlohmann::json list = devices_json();
  ASSERT_GE(list.size(), 1u);
  const int last = static_cast<int>(list.size()) - 1;
  if (!list[last].at("usable").get<bool>()) {
    GTEST_SKIP() << "the last device is not usable";
  }
  const nlohmann::json by_index = devices_json({"VKSLAM_DEVICE=" + std::to_string(last)});
  ASSERT_EQ(chosen(by_index).size(), 1u);
  EXPECT_EQ(chosen(by_index)[0].at("index").get<int>(), last);

  // A name selector is a case-insensitive part of the name: the first word, upper-cased.
  const std::string name = list[last].at("name").get<std::string>();
  std::string word = name.substr(0, name.find(' '));
  std::transform(word.begin(), word.end(), word.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  const nlohmann::json by_name = devices_json({"VKSLAM_DEVICE='" + word + "'"});
  ASSERT_EQ(chosen(by_name).size(), 1u);
  EXPECT_EQ(chosen(by_name)[0].at("name").get<std::string>().substr(0, word.size()),
            name.substr(0, word.size()));
}

TEST(DevicesCli, UnknownSelectorIsOneLineNamingIt) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"devices"}, {"devices", "--json"}}) {
    SCOPED_TRACE(args.back());
    const CommandResult r = run_vkslam(args, {"VKSLAM_DEVICE=no-such-gpu"});
    EXPECT_EQ(r.exit_code, 2);
    expect_one_line(r.err);
    EXPECT_THAT(r.err, HasSubstr("VKSLAM_DEVICE=no-such-gpu"));
    EXPECT_EQ(r.out, "");
  }
}

TEST(DevicesCli, OutOfRangeIndexIsOneLineNamingIt) {
  const CommandResult r = run_vkslam({"devices"}, {"VKSLAM_DEVICE=999"});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line(r.err);
  EXPECT_THAT(r.err, HasSubstr("999"));
  EXPECT_EQ(r.out, "");
}

TEST(DevicesCli, NoVulkanDriverIsOneLine) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"devices"}, {"devices", "--json"}}) {
    SCOPED_TRACE(args.back());
    const CommandResult r = run_vkslam(args, kNoDriver);
    EXPECT_EQ(r.exit_code, 2);
    expect_one_line(r.err);
    EXPECT_THAT(r.err, HasSubstr("no Vulkan device"));
    EXPECT_THAT(r.err, HasSubstr("mesa-vulkan-drivers"));
    EXPECT_EQ(r.out, "");
  }
}

TEST(DevicesCli, UnexpectedArgumentIsOneLine) {
  const CommandResult r = run_vkslam({"devices", "--bogus"});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line(r.err);
  EXPECT_THAT(r.err, HasSubstr("--bogus"));
  EXPECT_EQ(r.out, "");
}

}  // namespace
}  // namespace vkslam::test
