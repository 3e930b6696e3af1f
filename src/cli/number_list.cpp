#include "cli/number_list.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "util/error.hpp"

namespace vkslam::cli {

std::vector<double> parse_number_list(const std::string& text, std::size_t count,
                                      const std::string& option) {
  std::vector<double> values;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      values.push_back(std::stod(item, &used));
      if (used != item.size() || !std::isfinite(values.back())) {
        throw std::invalid_argument(item);
      }
    } catch (const std::exception&) {
      throw Error(option + " " + text + ": '" + item + "' is not a number");
    }
  }
  if (count ? values.size() != count : values.empty()) {
    throw Error(option + " " + text + ": expected " +
                (count ? std::to_string(count) : std::string("one or more")) +
                " comma-separated numbers");
  }
  return values;
}

}  // namespace vkslam::cli
