#pragma once
// Comma-separated numbers on the command line ("0.5,0.5,0", "fx,fy,cx,cy").
#include <cstddef>
#include <string>
#include <vector>

namespace vkslam::cli {

// Parses `text`, the value of `option`, into finite numbers: exactly `count` of them, or any
// number (at least one) when count is 0. Throws vkslam::Error naming the option and the item.
std::vector<double> parse_number_list(const std::string& text, std::size_t count,
                                      const std::string& option);

}  // namespace vkslam::cli
