#pragma once
// The DS-SLAM seed's Tables 4 (ATE) and 5 (translational RPE) on the synthetic world: five
// sequences mirroring TUM fr3 walking_xyz, walking_static, walking_rpy, walking_halfsphere and
// sitting_static (the same camera motions, two people in patterned clothes pacing close to the
// camera or sitting, in a room with plain walls, Kinect-like noise on), each run with no filtering,
// with DS-SLAM's filtering from the world's ground-truth person masks (oracle), and from the person
// network in fp32 and int8; and, to measure how far the people drag the run at all, the same world
// without its people, unfiltered ("empty"). With more than one world (seed), every statistic in
// Tables 4 and 5 is the median over the worlds, and a table per world follows: one world's people
// can drag the unfiltered pose or not.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "pipelines/synth/world.hpp"
#include "slam/dsslam/dsslam_run.hpp"
#include "slam/eval/evaluate.hpp"

namespace vkslam::slam::dsslam {

struct TableSequence {
  std::string name;  // "walking_xyz"
  synth::Motion motion;
  synth::PeopleAction action;
};
const std::vector<TableSequence>& table_sequences();
const std::vector<std::string>& table_methods();  // none, oracle, fp32, int8, empty

struct TablesOptions {
  std::uint32_t width = 320, height = 240, frames = 300;
  std::uint32_t seed = 1;   // the first world's
  std::uint32_t seeds = 3;  // worlds seed, seed + 1, ...
  std::string model = "builtin:person";
  // The people's: patterned, so that they hold a share of the keypoints, as TUM's walkers do.
  synth::Clothes clothes = synth::Clothes::Patterned;
  // The room's: plain, as TUM's fr3 office, so that the people hold a share of the keypoints
  // like TUM's walkers do (on the patchwork the walls outnumber them; docs/benchmarks.md).
  synth::Walls walls = synth::Walls::Plain;
  std::vector<std::string> sequences;  // empty: all five
  std::vector<std::string> methods;    // empty: all five
  DsslamRunOptions run;                // segmentation and precision set per method
  bool quiet = false;
};

struct TableEntry {
  std::string sequence, method;
  std::uint32_t seed = 1;  // of the world; 0 in a median over worlds
  ErrorStatistics ate, rpe;
  std::uint32_t frames = 0, tracked = 0, lost = 0;
  double wall_s = 0;
  // By the world's person masks (DsslamRunSummary): the median share of the extracted keypoints
  // on people, the mean share of the tracking inliers on them, and the frames whose pose rests on
  // them (more than a quarter of the inliers); what tells a world whose walkers drag the pose.
  double keypoints_on_people = 0, inliers_on_people = 0;
  std::uint32_t frames_resting_on_people = 0;
};

// Renders the sequences into out/sequences/ (and, for "empty", each again without its people, as
// <sequence>_empty: a link to an earlier sequence's where the two share a camera motion, as
// sitting_static and walking_static do, and so are one world without people), runs every method
// into out/runs/<sequence>/<method>/ (<sequence>_seed<k> with more than one world; the empty run
// of a linked world links to its twin's) and writes tables.md, tables.json and ate_rmse.png, into
// a folder swapped in when complete. Throws vkslam::Error for an unknown sequence or method.
std::vector<TableEntry> run_dsslam_tables(const TablesOptions& options,
                                          const std::filesystem::path& out_dir);

// One entry per sequence and method whose statistics (and frame counts) are the medians over the
// entries' worlds, seed 0; the entries themselves where they hold one world.
std::vector<TableEntry> median_over_worlds(const std::vector<TableEntry>& entries);

std::string format_tables_markdown(const std::vector<TableEntry>& entries);
nlohmann::json tables_json(const std::vector<TableEntry>& entries);
// ATE RMSE per sequence and method as grouped bars, each labelled with its value in mm, on a log
// scale of the whole decades around the data; over several worlds the bar is the median and a black
// line spans the smallest to the largest.
cv::Mat ate_bar_chart(const std::vector<TableEntry>& entries);

}  // namespace vkslam::slam::dsslam
