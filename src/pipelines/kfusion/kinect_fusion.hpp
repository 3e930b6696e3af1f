#pragma once
// KinectFusion as SLAMBench runs it, on the graph runtime: the front type of this pipeline.
//
// Per frame (SLAMBench's main loop):
//   preprocess   one graph: mm2meters, bilateral_filter, the pyramid, depth2vertex, vertex2normal
//   track        IcpTracker: a graph per level (track, reduce, reduce_final), replayed per ICP
//                iteration, coarse to fine; updatePose and checkPose on the host
//   integrate    when tracked and frame % integration_rate == 0, or in the first four frames
//   raycast      from frame 3 on: the reference maps for the next frame's tracking
//   render       every rendering_rate frames: render_depth, render_track, render_volume
// Poses are world_from_camera in the volume's frame: the volume spans [0, size]^3 and the first
// camera stands at initial_pos_factor * size looking along +z.
#include <Eigen/Geometry>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pipelines/kfusion/preprocess.hpp"
#include "pipelines/kfusion/tracking.hpp"
#include "pipelines/kfusion/types.hpp"
#include "pipelines/kfusion/volume.hpp"
#include "pipelines/kfusion/volume_file.hpp"
#include "vk/context.hpp"
#include "vk/graph.hpp"

namespace vkslam::kfusion {

// SLAMBench's parameters, by its long option names.
struct KinectFusionConfig {
  ImageSize input{640, 480};
  CameraK input_camera{481.2f, 480.0f, 319.5f, 239.5f};  // --camera, at the input size
  std::uint32_t compute_size_ratio = 1;                  // --compute-size-ratio
  VolumeDesc volume{256, 4.8f};                          // --volume-resolution, --volume-size
  glm::vec3 initial_pos_factor{0.5f, 0.5f, 0.0f};        // --init-pose
  std::uint32_t tracking_rate = 1;                       // --tracking-rate
  std::uint32_t integration_rate = 2;                    // --integration-rate
  std::uint32_t rendering_rate = 4;                      // --rendering-rate
  std::vector<int> pyramid_iterations{10, 5, 4};         // --pyramid-levels
  double icp_threshold = 1e-5;                           // --icp-threshold
  float mu_m = 0.1f;                                     // --mu
};

struct FrameResult {
  std::uint32_t frame = 0;
  bool tracked = false;
  bool integrated = false;
  bool rendered = false;
  int icp_iterations = 0;
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  std::map<std::string, double> kernel_ms;  // GPU time by kernel (summed over its nodes and runs)
  double gpu_ms = 0;                        // the sum of kernel_ms
};

class KinectFusion {
 public:
  KinectFusion(vk::Context& context, KinectFusionConfig config);
  ~KinectFusion();
  KinectFusion(const KinectFusion&) = delete;
  KinectFusion& operator=(const KinectFusion&) = delete;

  // One frame of depth in metres (CV_32FC1 at the input size, 0 = no data). With `known_pose`
  // the frame is mapped at that pose (volume frame) instead of tracked.
  FrameResult process(const cv::Mat& depth_m,
                      const std::optional<Eigen::Isometry3d>& known_pose = std::nullopt);

  Eigen::Isometry3d pose() const;
  Eigen::Isometry3d initial_pose() const;
  std::uint32_t frames() const;  // frames processed so far
  const KinectFusionConfig& config() const { return config_; }
  ImageSize compute_size() const;
  CameraK compute_camera() const;

  // The latest renders (BGR, compute size): depth, tracking result, shaded volume.
  cv::Mat render_depth() const;
  cv::Mat render_track() const;
  cv::Mat render_volume() const;
  // Raycasts the volume from any pose into depth (metres along z, 0 where no surface), for
  // checking the map against input frames.
  cv::Mat raycast_depth(const Eigen::Isometry3d& world_from_camera);

  VolumeFile volume_file() const;
  // Every graph of the pipeline, for reports.
  std::vector<const vk::Graph*> graphs() const;

 private:
  struct Impl;
  KinectFusionConfig config_;
  std::unique_ptr<Impl> impl_;
};

// The camera at compute size: the input camera divided by the ratio (SLAMBench's k / ratio).
CameraK compute_camera(const CameraK& input, std::uint32_t ratio);

}  // namespace vkslam::kfusion
