#pragma once
// Every annotated design of the seeds. Each seed's designs are built by one function in its own
// file (kinectfusion_designs.cpp, ...); catalogue() puts them together in a fixed order.
#include <string_view>
#include <vector>

#include "fpga/design.hpp"

namespace vkslam::fpga {

// The KinectFusion seed (kinectfusion-zynq-hls.txt): mm2meters, the bilateral filter, integrate,
// raycast and the whole frame, on the ZCU102 and the ZedBoard.
std::vector<Design> kinectfusion_designs();
// The HiLo ORB seed (hilo-orb-pynq.txt): its three streaming IPs and the whole extraction on the
// PYNQ-Z1.
std::vector<Design> orb_designs();
// The DS-SLAM seed (ds-slam-segnet-fpga.txt): SegNet's 26 convolutions in the seed's pipeline
// modes and the whole network on the Arria 10 GX 1150.
std::vector<Design> segnet_designs();
// The seeds' times for the same networks on CPUs and GPUs: the DS-SLAM seed's CPU and P4000, the
// dynamic-filtering seed's Jetson AGX Xavier (Table 7).
const std::vector<PublishedTime>& published_times();

const std::vector<Design>& catalogue();

// The catalogue's designs of one graph node ("kfusion/integrate"), for a pipeline to put beside
// its measured times. Empty when the node has none.
std::vector<Design> designs_for_node(std::string_view node);

}  // namespace vkslam::fpga
