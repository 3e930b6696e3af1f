// Two TUM trajectories (`timestamp tx ty tz qx qy qz qw` lines), ground truth and estimate (cut as
// fuzz_support.hpp says): parsed, then evaluated as `vkslam eval` does (association, alignment,
// ATE and RPE), and the ground truth looked up at the estimate's timestamps.
#include "fuzz_support.hpp"
#include "slam/eval/evaluate.hpp"
#include "slam/eval/trajectory.hpp"
#include "util/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vkslam::slam;
  const auto parts = vkslam::fuzz::split_parts(vkslam::fuzz::as_text(data, size), 2);
  try {
    const std::vector<StampedPose> gt = parse_tum_trajectory(parts[0], "gt.txt");
    const std::vector<StampedPose> est =
        parts.size() > 1 ? parse_tum_trajectory(parts[1], "est.txt") : gt;
    for (const StampedPose& p : est) {
      (void)pose_at_time(gt, p.timestamp, 0.02);
    }
    EvaluationOptions options;
    options.rpe_delta = 1 + size % 3;
    (void)evaluate_trajectory(gt, est, options);
    (void)format_tum_trajectory(est);
  } catch (const vkslam::Error&) {
  }
  return 0;
}
