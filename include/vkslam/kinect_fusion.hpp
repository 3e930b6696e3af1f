#pragma once
// vkslam::KinectFusion: dense RGB-D SLAM as SLAMBench's KinectFusion, on Vulkan compute graphs.
// Each depth frame is filtered (bilateral, a 3-level pyramid), tracked against the raycast of the
// map by projective ICP (point-to-plane, coarse to fine), fused into a truncated signed distance
// volume and raycast again for the next frame.
//
// Units and frames: depth in metres (or raw uint16 units, see depth_units_per_metre), lengths in
// metres, intrinsics in pixels at the input size. Poses are 4x4 rigid transforms world_from_camera
// (a camera point p_c maps to world point R p_c + t) in the volume's frame: the volume spans
// [0, volume_size_m]^3 and the first camera stands at initial_position_factor * volume_size_m
// looking along +z (x right, y down, as the camera's own axes).
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vkslam/context.hpp"
#include "vkslam/error.hpp"
#include "vkslam/graph.hpp"

namespace vkslam {

namespace kfusion {
class KinectFusion;
}

// SLAMBench's parameters (its long option names in comments) with its defaults.
struct KinectFusionConfig {
  std::uint32_t width = 640, height = 480;  // input depth size in pixels
  float fx = 481.2f, fy = 480.0f;           // --camera: focal lengths in pixels, at input size
  float cx = 319.5f, cy = 239.5f;           // principal point in pixels
  // Raw units per metre of CV_16U depth: 1000 (millimetres, SLAMBench's raw files and Kinect),
  // 5000 (TUM RGB-D's PNGs). Unused for CV_32F depth, which is metres.
  double depth_units_per_metre = 1000;
  std::uint32_t compute_size_ratio = 1;                   // --compute-size-ratio: 1, 2, 4 or 8
  std::uint32_t volume_resolution = 256;                  // --volume-resolution: voxels per side
  float volume_size_m = 4.8f;                             // --volume-size: metres per side
  float initial_position_factor[3] = {0.5f, 0.5f, 0.0f};  // --init-pose, fractions of the size
  std::uint32_t tracking_rate = 1;                        // --tracking-rate: track every N frames
  std::uint32_t integration_rate = 2;                     // --integration-rate: fuse every N frames
  std::uint32_t rendering_rate = 4;                       // --rendering-rate: render every N frames
  std::vector<int> pyramid_iterations{10, 5, 4};  // --pyramid-levels: ICP iterations, fine first
  double icp_threshold = 1e-5;                    // --icp-threshold
  float mu_m = 0.1f;                              // --mu: TSDF truncation distance in metres
};

struct KinectFusionFrame {
  std::uint32_t frame = 0;  // 0-based index of the frame among those processed
  bool tracked = false;     // ICP converged and passed SLAMBench's check (or a pose was given)
  bool integrated = false;  // the frame was fused into the volume
  bool rendered = false;    // render_depth/track/volume were refreshed by this frame
  int icp_iterations = 0;   // over all pyramid levels
  cv::Matx44d world_from_camera = cv::Matx44d::eye();  // the pose after this frame
  double gpu_ms = 0;  // GPU time of the frame's kernels (0 without timestamps)
};

// A triangle mesh of the zero crossing of the volume (marching cubes), in the volume's frame.
struct KinectFusionMesh {
  std::vector<cv::Vec3f> vertices_m;  // positions in metres
  std::vector<cv::Vec3f> normals;     // unit outward normals, one per vertex
  std::vector<cv::Vec3i> triangles;   // vertex indices, counter-clockwise seen from outside
};

class KinectFusion {
 public:
  // Allocates the volume and builds the graphs on `context` (which must outlive this object).
  // Throws vkslam::Error naming the parameter when config is invalid (for example an input size
  // not divisible by the compute size ratio, 0 or more than 6 pyramid levels, a rate of 0, a
  // non-positive mu), or when the device cannot run a kernel.
  KinectFusion(Context& context, const KinectFusionConfig& config);
  ~KinectFusion();
  KinectFusion(const KinectFusion&) = delete;
  KinectFusion& operator=(const KinectFusion&) = delete;

  // Processes one depth frame of the input size: CV_32FC1 metres or CV_16UC1 raw units (see
  // depth_units_per_metre); 0, negative or non-finite pixels mean no data. Tracks the camera
  // against the map, then fuses the frame at the tracked pose. With `world_from_camera` the
  // frame is fused at that pose instead of tracking (mapping with known poses). Throws
  // vkslam::Error for a frame of the wrong size or type, or a pose that is not a rigid transform.
  KinectFusionFrame process(const cv::Mat& depth,
                            const std::optional<cv::Matx44d>& world_from_camera = std::nullopt);

  cv::Matx44d pose() const;          // the latest world_from_camera
  cv::Matx44d initial_pose() const;  // the pose before the first frame
  const KinectFusionConfig& config() const { return config_; }
  std::uint32_t frames() const;  // frames processed so far

  // The latest renders, CV_8UC3 BGR at compute size (width / compute_size_ratio): the filtered
  // input depth, the tracking result per pixel (grey: tracked, colours: the ICP failure kinds) and
  // the volume raycast and shaded. Refreshed every rendering_rate frames; black before.
  cv::Mat render_depth() const;
  cv::Mat render_track() const;
  cv::Mat render_volume() const;
  // Raycasts the volume from any pose into a CV_32FC1 depth map at compute size: metres along
  // the camera's z, 0 where the ray meets no surface.
  cv::Mat raycast_depth(const cv::Matx44d& world_from_camera);

  // Marching cubes over the whole volume on the GPU.
  KinectFusionMesh mesh() const;
  // Writes mesh() as binary little-endian PLY (x y z nx ny nz float, vertex_indices) to `path`,
  // atomically (a temporary name, then renamed). Throws vkslam::Error naming the path when it
  // cannot be written.
  void write_mesh_ply(const std::string& path) const;

  // The graphs of the pipeline with their per-node times and traffic so far.
  std::vector<GraphInfo> graphs() const;

 private:
  Context* context_;
  KinectFusionConfig config_;
  std::unique_ptr<kfusion::KinectFusion> impl_;
};

}  // namespace vkslam
