#pragma once
// The whole public API of vkslam: the context, the graph reports and one front type a pipeline.
// Link vkslam::vkslam (find_package(vkslam)) to use it; see docs/api.md.
#include "vkslam/context.hpp"
#include "vkslam/dynamic_filter.hpp"
#include "vkslam/error.hpp"
#include "vkslam/fastslam.hpp"
#include "vkslam/graph.hpp"
#include "vkslam/kinect_fusion.hpp"
#include "vkslam/network.hpp"
#include "vkslam/orb_extractor.hpp"
#include "vkslam/precision.hpp"
#include "vkslam/segmenter.hpp"
#include "vkslam/version.hpp"
