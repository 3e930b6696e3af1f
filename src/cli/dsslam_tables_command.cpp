// `vkslam dsslam-tables`: the DS-SLAM seed's Tables 4 and 5 regenerated on the synthetic world.
#include <cstdio>
#include <memory>

#include "cli/command.hpp"
#include "cli/number_list.hpp"
#include "cli/odometry_options.hpp"
#include "slam/dsslam/dsslam_tables.hpp"
#include "util/error.hpp"

namespace vkslam::cli {
namespace {

struct TablesCommandOptions {
  std::string out;
  std::vector<std::string> sequences, methods;
  std::string moving_test = "auto";
  std::string flow = "auto";
  std::string clothes = "patterned";
  std::string walls = "plain";
  slam::dsslam::TablesOptions tables;
  OdometryFlags odometry_flags;
  bool json = false;
};

int run(TablesCommandOptions& o) {
  if (o.out.empty()) {
    throw Error("--out: an output folder is required");
  }
  apply_odometry_flags(o.odometry_flags, o.tables.run.odometry);
  o.tables.sequences = o.sequences;
  o.tables.methods = o.methods;
  o.tables.run.moving.test = slam::dsslam::parse_motion_test(o.moving_test);
  o.tables.run.flow = slam::dsslam::parse_flow_place(o.flow);
  o.tables.clothes = synth::parse_clothes(o.clothes);
  o.tables.walls = synth::parse_walls(o.walls);
  o.tables.quiet = o.tables.quiet || o.json;
  const auto entries = slam::dsslam::run_dsslam_tables(o.tables, o.out);
  if (o.json) {
    std::printf("%s\n", slam::dsslam::tables_json(entries).dump(2).c_str());
    return 0;
  }
  std::printf("%s", slam::dsslam::format_tables_markdown(entries).c_str());
  std::printf("wrote %s/{tables.md,tables.json,ate_rmse.png,sequences/,runs/}\n", o.out.c_str());
  return 0;
}

const Registration registration{{
    "dsslam-tables",
    "The DS-SLAM seed's Tables 4 and 5 (ATE, RPE) on five synthetic fr3-like sequences: no "
    "filtering, oracle masks, the network in fp32 and int8, and each world without its people",
    [](CLI::App& app) {
      auto o = std::make_shared<TablesCommandOptions>();
      app.add_option("--out", o->out, "Output folder (replaced only when complete)")->required();
      app.add_option("--width", o->tables.width, "Image width of the sequences")
          ->check(CLI::Range(64u, 4096u))
          ->capture_default_str();
      app.add_option("--height", o->tables.height, "Image height of the sequences")
          ->check(CLI::Range(48u, 4096u))
          ->capture_default_str();
      app.add_option("--frames", o->tables.frames, "Frames per sequence")
          ->check(CLI::Range(10u, 100000u))
          ->capture_default_str();
      app.add_option("--seed", o->tables.seed, "Seed of the (first) synthetic world")
          ->capture_default_str();
      app.add_option("--seeds", o->tables.seeds,
                     "Worlds to run (seeds --seed, --seed + 1, ...); the tables give the median "
                     "over them and each world's ATE")
          ->check(CLI::Range(1u, 100u))
          ->capture_default_str();
      app.add_option("--model", o->tables.model, "The person network for fp32 and int8")
          ->capture_default_str();
      app.add_option("--sequences", o->sequences,
                     "Only these of walking_xyz, walking_static, walking_rpy, walking_halfsphere, "
                     "sitting_static")
          ->delimiter(',');
      app.add_option("--methods", o->methods,
                     "Only these of none, oracle, fp32, int8, empty (no filtering, in the same "
                     "world without its people)")
          ->delimiter(',');
      app.add_option("--clothes", o->clothes,
                     "What the people wear, as vkslam synth's (striped, patterned)")
          ->check(CLI::IsMember({"striped", "patterned"}))
          ->capture_default_str();
      app.add_option("--walls", o->walls,
                     "The room's walls and ceiling, as vkslam synth's (patchwork, plain)")
          ->check(CLI::IsMember({"patchwork", "plain"}))
          ->capture_default_str();
      app.add_option("--moving-test", o->moving_test,
                     "The moving-consistency check's test, as vkslam dsslam's (auto, epipolar)")
          ->check(CLI::IsMember({"auto", "epipolar"}))
          ->capture_default_str();
      app.add_option("--flow", o->flow,
                     "Where the check's flow runs, as vkslam dsslam's (auto, host, gpu)")
          ->check(CLI::IsMember({"auto", "host", "gpu"}))
          ->capture_default_str();
      app.add_option("--moving-baseline", o->tables.run.moving_baseline_frames,
                     "Frames back whose corners the moving-consistency check tracks into each "
                     "frame (1: the previous frame, as DS-SLAM)")
          ->check(CLI::Range(std::uint32_t{1}, std::uint32_t{1000}))
          ->capture_default_str();
      add_odometry_options(app, o->tables.run.odometry, o->odometry_flags);
      app.add_flag("--quiet", o->tables.quiet, "No progress on stderr");
      app.add_flag("--json", o->json, "Print tables.json");
      return [o] { return run(*o); };
    },
}};

}  // namespace
}  // namespace vkslam::cli
