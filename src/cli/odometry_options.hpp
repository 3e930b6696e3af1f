#pragma once
// The feature-odometry options every command that tracks with it shares (`orbvo`, `dsslam`,
// `dsslam-tables`): RANSAC, the refinement's weighting, keyframes and the depth range. The RANSAC
// seed is left to each command, as `dsslam-tables` has --seed for its worlds.
#include <CLI/CLI.hpp>

#include "slam/features/feature_odometry.hpp"

namespace vkslam::cli {

struct OdometryFlags {
  bool metric_ransac = false;
  bool unweighted = false;
};

void add_odometry_options(CLI::App& app, slam::FeatureOdometryOptions& odometry,
                          OdometryFlags& flags);

// Sets the options the flags stand for. Throws vkslam::Error naming the option when the depth
// range is empty.
void apply_odometry_flags(const OdometryFlags& flags, slam::FeatureOdometryOptions& odometry);

}  // namespace vkslam::cli
