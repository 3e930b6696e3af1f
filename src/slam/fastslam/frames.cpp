#include "slam/fastslam/frames.hpp"

#include <algorithm>
#include <cmath>
#include <glm/glm.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "pipelines/fastslam/reference.hpp"
#include "pipelines/synth/renderer.hpp"
#include "pipelines/synth/world.hpp"

namespace vkslam::slam::fastslam {
namespace {

cv::Mat zero_mean_patch(const cv::Mat& gray, cv::Point2f at, int r) {
  const int x = int(std::lround(at.x)), y = int(std::lround(at.y));
  if (x - r < 0 || y - r < 0 || x + r >= gray.cols || y + r >= gray.rows) {
    return {};
  }
  cv::Mat patch;
  gray(cv::Rect(x - r, y - r, 2 * r + 1, 2 * r + 1)).convertTo(patch, CV_32F);
  patch -= cv::mean(patch)[0];
  return patch;
}

double zmssd_per_pixel(const cv::Mat& a, const cv::Mat& b) {
  const double d = cv::norm(a, b, cv::NORM_L2SQR);
  return d / double(a.total());
}

}  // namespace

synth::Scene landmark_scene(const World& world) {
  synth::Scene scene;
  scene.room_size = {float(world.room_width_m), float(world.room_depth_m), 2.6f};
  scene.light = {float(world.room_width_m / 2), float(world.room_depth_m / 2), 2.4f};
  scene.texture_seed = world.seed;
  const double cx = world.room_width_m / 2, cy = world.room_depth_m / 2;
  for (const Eigen::Vector3d& l : world.landmarks) {
    // the box's thin local y axis, (-sin yaw, cos yaw), faces the room's centre
    const float yaw = float(std::atan2(-(cx - l.x()), cy - l.y()));
    scene.boxes.push_back({glm::vec3(float(l.x()), float(l.y()), float(l.z())), yaw,
                           glm::vec3(0.09f, 0.012f, 0.09f), synth::kPicture});
  }
  return scene;
}

ImageFrontend::ImageFrontend(vk::Context& context, const World& world, FrontendConfig config)
    : world_(&world), config_(config), templates_(config.capacity) {
  synth::WorldConfig wc;
  wc.camera.fx = world.camera.fx;
  wc.camera.fy = world.camera.fy;
  wc.camera.cx = world.camera.cx;
  wc.camera.cy = world.camera.cy;
  wc.camera.width = world.camera.width;
  wc.camera.height = world.camera.height;
  wc.people = 0;
  wc.noise = false;
  wc.seed = world.seed;
  renderer_ = std::make_unique<synth::SyntheticRenderer>(context, wc, landmark_scene(world));
}

ImageFrontend::~ImageFrontend() = default;

void ImageFrontend::render(const RobotPose& truth) {
  const double c = std::cos(truth.yaw), s = std::sin(truth.yaw);
  glm::dmat4 pose(1.0);
  pose[0] = glm::dvec4(s, -c, 0, 0);  // camera x: right
  pose[1] = glm::dvec4(0, 0, -1, 0);  // camera y: down
  pose[2] = glm::dvec4(c, s, 0, 0);   // camera z: forward
  pose[3] = glm::dvec4(truth.x, truth.y, world_->camera.height_m, 1);
  const synth::RenderedFrame frame = renderer_->render_view(frame_++, pose, {});
  cv::cvtColor(frame.rgb_bgr, gray_, cv::COLOR_BGR2GRAY);
}

Associate ImageFrontend::associate() {
  return [this](const RobotPose& best, const std::vector<Landmark>& best_map) {
    return match(best_map, best);
  };
}

std::vector<Observation> ImageFrontend::match(const std::vector<Landmark>& best_map,
                                              const RobotPose& best) {
  std::vector<cv::KeyPoint> corners;
  cv::FAST(gray_, corners, config_.fast_threshold, true);
  std::sort(corners.begin(), corners.end(),
            [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.response > b.response; });
  std::vector<bool> taken(corners.size(), false);
  vkslam::fastslam::FilterParams p;
  p.fx = float(world_->camera.fx);
  p.fy = float(world_->camera.fy);
  p.cx = float(world_->camera.cx);
  p.cy = float(world_->camera.cy);
  const int r = config_.patch_radius;
  std::vector<Observation> matched, fresh;
  std::vector<cv::Point2f> predicted;
  for (std::uint32_t slot = 0; slot < next_slot_ && slot < best_map.size(); ++slot) {
    const Landmark& lm = best_map[slot];
    if (lm.used == 0 || templates_[slot].empty()) {
      continue;
    }
    const auto pr = vkslam::fastslam::reference::project(p, best.x, best.y, best.yaw, lm);
    if (!pr.visible || pr.u < r || pr.v < r || pr.u >= gray_.cols - r || pr.v >= gray_.rows - r) {
      continue;
    }
    predicted.emplace_back(float(pr.u), float(pr.v));
    double best_score = config_.max_zmssd_per_pixel;
    int best_index = -1;
    for (std::size_t k = 0; k < corners.size(); ++k) {
      if (taken[k] ||
          std::hypot(corners[k].pt.x - pr.u, corners[k].pt.y - pr.v) > config_.search_radius_px) {
        continue;
      }
      const cv::Mat patch = zero_mean_patch(gray_, corners[k].pt, r);
      if (patch.empty()) {
        continue;
      }
      const double score = zmssd_per_pixel(patch, templates_[slot]);
      if (score < best_score) {
        best_score = score;
        best_index = int(k);
      }
    }
    if (best_index >= 0) {
      taken[best_index] = true;
      matched.push_back({slot, 0, corners[best_index].pt.x, corners[best_index].pt.y});
    }
  }
  if (matched.size() < config_.target_matched) {
    std::vector<cv::Point2f> kept;
    for (std::size_t k = 0;
         k < corners.size() && fresh.size() < config_.max_new && next_slot_ < config_.capacity;
         ++k) {
      const cv::Point2f pt = corners[k].pt;
      const auto near = [&](const cv::Point2f& q) {
        return std::hypot(q.x - pt.x, q.y - pt.y) < config_.new_spacing_px;
      };
      if (taken[k] || std::any_of(predicted.begin(), predicted.end(), near) ||
          std::any_of(kept.begin(), kept.end(), near)) {
        continue;
      }
      cv::Mat patch = zero_mean_patch(gray_, pt, r);
      if (patch.empty() || cv::norm(patch, cv::NORM_L2SQR) / double(patch.total()) < 200) {
        continue;  // too flat to match again
      }
      templates_[next_slot_] = patch;
      fresh.push_back({next_slot_, 1, pt.x, pt.y});
      kept.push_back(pt);
      ++next_slot_;
    }
  }
  matched.insert(matched.end(), fresh.begin(), fresh.end());
  return matched;
}

}  // namespace vkslam::slam::fastslam
