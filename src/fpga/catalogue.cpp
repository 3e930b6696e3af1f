#include "fpga/catalogue.hpp"

namespace vkslam::fpga {

const std::vector<Design>& catalogue() {
  static const std::vector<Design> all = [] {
    std::vector<Design> designs;
    for (std::vector<Design> (*seed)() : {&kinectfusion_designs, &orb_designs, &segnet_designs}) {
      for (Design& design : seed()) {
        designs.push_back(std::move(design));
      }
    }
    return designs;
  }();
  return all;
}

std::vector<Design> designs_for_node(std::string_view node) {
  std::vector<Design> found;
  for (const Design& design : catalogue()) {
    if (design.name == node) {
      found.push_back(design);
    }
  }
  return found;
}

}  // namespace vkslam::fpga
