#include <gtest/gtest.h>

#include <sys/resource.h>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>

#include "pipelines/kfusion/tracking.hpp"
#include "pipelines/kfusion/tracking_reference.hpp"
#include "support/random.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"

namespace vkslam {
namespace {

using kfusion::CameraK;
using kfusion::Reduction;
using kfusion::TrackData;
using kfusion::Twist;

constexpr double kPi = 3.14159265358979323846;
constexpr double kFloatEps = 1.0 / 16777216.0;  // 2^-24, float's unit roundoff

Eigen::Matrix4d random_pose(std::mt19937& rng, double max_angle_rad, double max_translation_m) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Vector3d axis(u(rng), u(rng), u(rng));
  axis.normalize();
  Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
  pose.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(max_angle_rad * (0.5 + 0.5 * u(rng)), axis).toRotationMatrix();
  pose.topRightCorner<3, 1>() = max_translation_m * Eigen::Vector3d(u(rng), u(rng), u(rng));
  return pose;
}

Eigen::Vector3d random_unit(std::mt19937& rng) {
  std::normal_distribution<double> g;
  return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
}

// A unit vector at `angle_rad` from n.
Eigen::Vector3d tilted(std::mt19937& rng, const Eigen::Vector3d& n, double angle_rad) {
  const Eigen::Vector3d side = n.cross(random_unit(rng)).normalized();
  return std::cos(angle_rad) * n + std::sin(angle_rad) * side;
}

glm::vec4 to_vec4(const Eigen::Vector3d& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z()), 0.0f};
}
Eigen::Vector3d xyz(const glm::vec4& v) {
  return {v.x, v.y, v.z};
}
glm::vec4 invalid_normal() {
  return {kfusion::kInvalidNormal, 0, 0, 0};
}

Eigen::Vector3d transform(const Eigen::Matrix4d& m, const Eigen::Vector3d& p) {
  return (m * p.homogeneous()).head<3>();
}

// Vertex and normal maps, vec4 per pixel.
struct Maps {
  std::uint32_t width = 0, height = 0;
  std::vector<glm::vec4> vertex, normal;
  Maps(std::uint32_t w, std::uint32_t h)
      : width(w), height(h), vertex(std::size_t{w} * h), normal(std::size_t{w} * h) {}
};

// A random scene for track: reference maps whose points lie on the reference camera's rays, and
// input points placed, per pixel, to draw every result code: no input, outside the reference
// image or behind its camera, on a reference pixel without a normal, too far along the
// reference ray, with a normal beyond the threshold, or a match.
struct TrackScene {
  CameraK k;
  Eigen::Matrix4d raycast_pose, world_from_camera, view;
  Maps ref, in;
};

TrackScene random_track_scene(std::mt19937& rng, std::uint32_t ref_w, std::uint32_t ref_h,
                              std::uint32_t in_w, std::uint32_t in_h) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  TrackScene s{{}, {}, {}, {}, Maps(ref_w, ref_h), Maps(in_w, in_h)};
  s.k = {static_cast<float>(ref_w * (0.7 + 0.3 * u(rng))),
         static_cast<float>(ref_w * (0.7 + 0.3 * u(rng))), ref_w / 2.0f - 0.5f,
         ref_h / 2.0f - 0.5f};
  s.raycast_pose = random_pose(rng, kPi, 2.0);
  s.world_from_camera = random_pose(rng, kPi, 2.0);
  s.view = kfusion::reference_view(s.k, s.raycast_pose);
  const Eigen::Vector3d ref_center = s.raycast_pose.topRightCorner<3, 1>();
  auto ref_point = [&](double px, double py, double depth) {
    const Eigen::Vector3d ray((px - s.k.cx) / s.k.fx, (py - s.k.cy) / s.k.fy, 1.0);
    return transform(s.raycast_pose, depth * ray);
  };
  for (std::uint32_t y = 0; y < ref_h; ++y) {
    for (std::uint32_t x = 0; x < ref_w; ++x) {
      const std::size_t i = std::size_t{y} * ref_w + x;
      s.ref.vertex[i] = to_vec4(ref_point(x, y, 0.5 + 2.5 * u(rng)));
      s.ref.normal[i] = u(rng) < 0.12 ? invalid_normal() : to_vec4(random_unit(rng));
    }
  }
  const Eigen::Matrix4d camera_from_world = s.world_from_camera.inverse();
  const Eigen::Matrix3d to_camera = camera_from_world.topLeftCorner<3, 3>();
  for (std::size_t i = 0; i < s.in.vertex.size(); ++i) {
    const double category = u(rng);
    Eigen::Vector3d world = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal_world = random_unit(rng);
    if (category < 0.10) {  // outside the image, or behind the reference camera
      const double side = u(rng);
      const double px = side < 0.25  ? -1.0 - 20 * u(rng)
                        : side < 0.5 ? ref_w + 20 * u(rng)
                                     : u(rng) * (ref_w - 1);
      const double py = side >= 0.5 && side < 0.75 ? -1.0 - 20 * u(rng)
                        : side >= 0.75             ? ref_h + 20 * u(rng)
                                                   : u(rng) * (ref_h - 1);
      world = ref_point(px, py, u(rng) < 0.2 ? -1.0 - u(rng) : 0.5 + 2.5 * u(rng));
    } else {
      // On the ray of a random reference pixel, so it projects there.
      const std::size_t r = (rng() % ref_h) * ref_w + rng() % ref_w;
      const Eigen::Vector3d ref_vertex = xyz(s.ref.vertex[r]);
      const Eigen::Vector3d ray = (ref_vertex - ref_center).normalized();
      const Eigen::Vector3d ref_normal =
          s.ref.normal[r].x == kfusion::kInvalidNormal ? random_unit(rng) : xyz(s.ref.normal[r]);
      const bool too_far = u(rng) < 0.2;
      world = ref_vertex + (too_far ? 0.12 + 0.3 * u(rng) : 0.09 * (2 * u(rng) - 1)) * ray;
      const bool wrong_normal = u(rng) < 0.2;
      normal_world = tilted(rng, ref_normal, wrong_normal ? 0.7 + 2 * u(rng) : 0.6 * u(rng));
    }
    s.in.vertex[i] = to_vec4(transform(camera_from_world, world));
    s.in.normal[i] = to_vec4(to_camera * normal_world);
    if (u(rng) < 0.06) {
      s.in.normal[i] = invalid_normal();
    } else if (u(rng) < 0.03) {
      s.in.vertex[i] = glm::vec4(0.0f);  // no depth
    }
  }
  return s;
}

// How near the pixel came to deciding otherwise, in double: the distance of its projection from
// a pixel edge or the image border (pixels), of |diff| from the distance threshold (m) and of
// the normals' cosine from the normal threshold. Float and double may decide such pixels
// differently.
bool near_a_decision_edge(const TrackScene& s, std::size_t i, double dist_threshold,
                          double normal_threshold) {
  const Eigen::Vector3d p = transform(s.world_from_camera, xyz(s.in.vertex[i]));
  const Eigen::Vector3d q = transform(s.view, p);
  if (std::abs(q.z()) < 1e-3) {
    return true;
  }
  const double px = q.x() / q.z() + 0.5, py = q.y() / q.z() + 0.5;
  const double edge_px = 1e-3;
  auto near_edge = [&](double c, double size) {
    return std::abs(c - std::round(c)) < edge_px || std::abs(c - (size - 1)) < edge_px;
  };
  if (near_edge(px, s.ref.width) || near_edge(py, s.ref.height)) {
    return true;
  }
  if (q.z() <= 0 || px < 0 || py < 0 || px > s.ref.width - 1.0 || py > s.ref.height - 1.0) {
    return false;
  }
  const std::size_t r = static_cast<std::size_t>(py) * s.ref.width + static_cast<std::size_t>(px);
  const double dist = (xyz(s.ref.vertex[r]) - p).norm();
  const Eigen::Vector3d n = s.world_from_camera.topLeftCorner<3, 3>() * xyz(s.in.normal[i]);
  return std::abs(dist - dist_threshold) < 1e-5 ||
         std::abs(n.dot(xyz(s.ref.normal[r])) - normal_threshold) < 1e-5;
}

vk::Buffer upload_map(vk::Context& context, const char* name, const std::vector<glm::vec4>& m) {
  vk::Buffer b(context, name, m.size() * sizeof(glm::vec4), vk::Tier::Dram);
  b.upload(std::span<const glm::vec4>(m));
  return b;
}

// track against its double-precision reference on random maps and poses, at full size and at
// pyramid level 1, every result code drawn.
TEST(KfusionTracking, TrackMatchesTheCpuReference) {
  vk::Context& context = test::context();
  std::mt19937 rng(vkslam::test::fresh_seed());
  const kfusion::TrackingConfig config;
  struct Case {
    std::uint32_t ref_w, ref_h, in_w, in_h;
  };
  for (const Case c : {Case{80, 60, 80, 60}, Case{80, 60, 40, 30}, Case{88, 56, 44, 28}}) {
    SCOPED_TRACE(std::to_string(c.in_w) + "x" + std::to_string(c.in_h) + " into " +
                 std::to_string(c.ref_w) + "x" + std::to_string(c.ref_h));
    const TrackScene s = random_track_scene(rng, c.ref_w, c.ref_h, c.in_w, c.in_h);
    const std::size_t n = s.in.vertex.size();

    vk::Buffer in_vertex = upload_map(context, "in vertex", s.in.vertex);
    vk::Buffer in_normal = upload_map(context, "in normal", s.in.normal);
    vk::Buffer ref_vertex = upload_map(context, "ref vertex", s.ref.vertex);
    vk::Buffer ref_normal = upload_map(context, "ref normal", s.ref.normal);
    vk::Buffer params(context, "track params", sizeof(kfusion::TrackParams), vk::Tier::Host);
    const kfusion::TrackParams p = kfusion::make_track_params(s.world_from_camera, s.view);
    params.upload(&p, sizeof(p));
    // One spare row past the end, poisoned: track must not touch it.
    vk::Buffer out(context, "track data", (n + 1) * sizeof(TrackData), vk::Tier::Dram);
    out.fill(0x7FC00000u);
    vk::Kernel kernel(context, kfusion::track_desc(c.in_w, c.in_h, c.ref_w, c.ref_h, config));
    vk::Graph graph(context, "track");
    graph.dispatch("track", kernel, kfusion::track_groups(c.in_w, c.in_h))
        .read(0, in_vertex)
        .read(1, in_normal)
        .read(2, ref_vertex)
        .read(3, ref_normal)
        .read(4, params)
        .write(5, out);
    graph.run();
    const std::vector<TrackData> got = out.download_as<TrackData>(n + 1);

    std::vector<TrackData> want(n);
    kfusion::track_reference(want, s.in.vertex, s.in.normal, c.in_w, c.in_h, s.ref.vertex,
                             s.ref.normal, c.ref_w, c.ref_h, s.world_from_camera, s.view,
                             config.dist_threshold_m, config.normal_threshold);

    std::map<int, std::size_t> codes;
    std::size_t edge_cases = 0;
    for (std::size_t i = 0; i < n; ++i) {
      ++codes[want[i].result];
      if (got[i].result != want[i].result) {
        ASSERT_TRUE(near_a_decision_edge(s, i, config.dist_threshold_m, config.normal_threshold))
            << "pixel " << i << ": result " << got[i].result << ", reference " << want[i].result;
        ++edge_cases;
        continue;
      }
      if (want[i].result != kfusion::kTrackOk) {
        ASSERT_EQ(got[i].error, 0.0f) << "pixel " << i;
        for (int k = 0; k < 6; ++k) {
          ASSERT_EQ(got[i].J[k], 0.0f) << "pixel " << i;
        }
        continue;
      }
      // Points and translations up to about 5 m, in float: each transformed coordinate is off by
      // a few ulp of 5 m (about 2e-6 m), and error and cross(p, n) add three such terms. 2e-5
      // leaves a factor of 3 or more. J[0..2] is the reference normal itself: exact.
      EXPECT_NEAR(got[i].error, want[i].error, 2e-5) << "pixel " << i;
      for (int k = 0; k < 3; ++k) {
        ASSERT_EQ(got[i].J[k], want[i].J[k]) << "pixel " << i;
        EXPECT_NEAR(got[i].J[3 + k], want[i].J[3 + k], 2e-5) << "pixel " << i;
      }
    }
    EXPECT_TRUE(std::isnan(got[n].error)) << "track wrote past its rows";
    EXPECT_LE(edge_cases, n / 500);
    for (int code : {1, -1, -2, -3, -4, -5}) {
      EXPECT_GE(codes[code], n / 50) << "result " << code << " was drawn too rarely to test";
    }
  }
}

// A random TrackData array: 60% inliers, failures of every code with NaN error and J (SLAMBench
// leaves them unwritten, so reduce must ignore them).
std::vector<TrackData> random_track_data(std::mt19937& rng, std::size_t n) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<TrackData> rows(n);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (TrackData& row : rows) {
    if (rng() % 10 < 6) {
      row.result = kfusion::kTrackOk;
      row.error = 0.1f * u(rng);
      for (int k = 0; k < 3; ++k) {
        row.J[k] = u(rng);
        row.J[3 + k] = 3.0f * u(rng);
      }
    } else {
      row.result = -1 - static_cast<int>(rng() % 5);
      row.error = nan;
      std::fill(std::begin(row.J), std::end(row.J), nan);
    }
  }
  return rows;
}

// reduce + reduce_final against a double-precision sum: counts exact, sums to float rounding.
TEST(KfusionTracking, ReduceMatchesADoubleSum) {
  vk::Context& context = test::context();
  std::mt19937 rng(vkslam::test::fresh_seed());
  for (std::uint32_t n : {1u, 1000u, 1024u, 19200u + 37u, 76800u}) {
    SCOPED_TRACE(std::to_string(n) + " rows");
    const std::vector<TrackData> rows = random_track_data(rng, n);
    vk::Buffer data(context, "track data", n * sizeof(TrackData), vk::Tier::Dram);
    data.upload(std::span<const TrackData>(rows));
    const std::uint32_t groups = kfusion::reduce_groups(n);
    vk::Buffer partials(context, "partials", groups * kfusion::kReduceSize * 4, vk::Tier::Channel);
    vk::Buffer out(context, "reduction", kfusion::kReduceSize * 4, vk::Tier::Host);
    partials.fill(0x7FC00000u);
    out.fill(0x7FC00000u);
    vk::Kernel reduce(context, kfusion::reduce_desc(n));
    vk::Kernel reduce_final(context, kfusion::reduce_final_desc(n));
    vk::Graph graph(context, "reduce");
    graph.dispatch("reduce", reduce, {groups}).read(0, data).write(1, partials);
    graph.dispatch("reduce_final", reduce_final, {1}).read(0, partials).write(1, out);
    graph.run();
    const Reduction got = [&] {
      Reduction r{};
      out.download(r.data(), sizeof(r));
      return r;
    }();

    const std::array<double, kfusion::kReduceSize> want = kfusion::reduce_reference(rows);
    // The same sums of |term|: any summation order whose every term passes through at most d
    // float additions, after a product rounded once, is off by at most gamma_(d+1) sum |term|
    // (Higham, Accuracy and Stability, 4.2), gamma_k = k u / (1 - k u), u = 2^-24.
    std::array<double, kfusion::kReduceSize> magnitude{};
    for (const TrackData& row : rows) {
      if (row.result < 1) {
        continue;
      }
      std::array<double, 7> v{row.error};
      std::copy(std::begin(row.J), std::end(row.J), v.begin() + 1);
      magnitude[0] += v[0] * v[0];
      for (int c = 0; c < 6; ++c) {
        magnitude[1 + c] += std::abs(v[0] * v[1 + c]);
      }
      int slot = 7;
      for (int r = 1; r < 7; ++r) {
        for (int c = r; c < 7; ++c) {
          magnitude[slot++] += std::abs(v[r] * v[c]);
        }
      }
    }
    const double d = kfusion::reduce_summation_depth(n) + 1;
    const double gamma = d * kFloatEps / (1 - d * kFloatEps);
    for (int k = 0; k < 28; ++k) {
      EXPECT_NEAR(got[k], want[k], gamma * magnitude[k] + 1e-30) << "sum " << k;
    }
    // Counts are integers below 2^24: float adds them exactly.
    for (int k = 28; k < 32; ++k) {
      EXPECT_EQ(got[k], want[k]) << "count " << k;
    }
    EXPECT_EQ(got[28] + got[29] + got[30] + got[31], static_cast<float>(n));
  }
}

// The 32 sums of rows J_i with residuals e_i = J_i x, computed in double and rounded to float.
Reduction reduction_of(const std::vector<Twist>& jacobians, const Twist& x) {
  std::array<double, kfusion::kReduceSize> s{};
  for (const Twist& j : jacobians) {
    const double e = j.dot(x);
    s[0] += e * e;
    int slot = 7;
    for (int r = 0; r < 6; ++r) {
      s[1 + r] += e * j(r);
      for (int c = r; c < 6; ++c) {
        s[slot++] += j(r) * j(c);
      }
    }
    s[28] += 1;
  }
  Reduction out{};
  std::transform(s.begin(), s.end(), out.begin(), [](double v) { return static_cast<float>(v); });
  return out;
}

TEST(KfusionTracking, UpdatePoseSolvesTheNormalEquationsAndAppliesExpOnTheLeft) {
  std::mt19937 rng(vkslam::test::fresh_seed());
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Twist> jacobians(200);
  for (Twist& j : jacobians) {
    j.head<3>() = random_unit(rng);
    j.tail<3>() = 2.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  }
  Twist x;
  x << 0.02, -0.03, 0.01, 0.01, 0.02, -0.015;
  // Float sums of a well-conditioned system (about 1e2): x to about 1e-6 relative.
  const Twist solved = kfusion::solve_icp(reduction_of(jacobians, x));
  EXPECT_LT((solved - x).norm(), 1e-5 * x.norm());

  const Eigen::Matrix4d start = random_pose(rng, 1.0, 1.0);
  Eigen::Matrix4d pose = start;
  EXPECT_FALSE(kfusion::update_pose(pose, reduction_of(jacobians, x), 1e-5));
  EXPECT_LT((pose - util::se3_exp(solved).matrix() * start).norm(), 1e-12);

  // Converged when the step is below icp_threshold.
  Twist tiny = x * (1e-6 / x.norm());
  pose = start;
  EXPECT_TRUE(kfusion::update_pose(pose, reduction_of(jacobians, tiny), 1e-5));

  // A direction no row constrains (rotation about x never appears), and one the rows constrain
  // 1e4 times more weakly than the others (its singular value about 1e-8 of the largest, under
  // the 1e-6 cut): SVD leaves both at zero, as TooN's backsub(b, 1e6) does, rather than dividing
  // by nothing or by rounding noise. Dropping the weak direction moves the others by about 1e-4
  // of it (its coupling), hence the looser tolerance there.
  for (const double column_scale : {0.0, 1e-4}) {
    std::vector<Twist> weak = jacobians;
    for (Twist& j : weak) {
      j(3) *= column_scale;
    }
    const Twist partial = kfusion::solve_icp(reduction_of(weak, x));
    Twist expected = x;
    expected(3) = 0;
    EXPECT_LT((partial - expected).norm(), (column_scale == 0 ? 1e-5 : 1e-3) * x.norm())
        << "column scale " << column_scale << ": " << partial.transpose();
  }

  // No inliers: no step, and converged.
  pose = start;
  EXPECT_TRUE(kfusion::update_pose(pose, Reduction{}, 1e-5));
  EXPECT_EQ(pose, start);
}

TEST(KfusionTracking, CheckPoseRejectsFewInliersOrALargeResidual) {
  const kfusion::TrackingConfig config;
  const std::uint32_t w = 320, h = 240;
  const double pixels = w * h;
  std::mt19937 rng(vkslam::test::fresh_seed());
  const Eigen::Matrix4d old_pose = random_pose(rng, 1.0, 1.0);
  const Eigen::Matrix4d new_pose = random_pose(rng, 1.0, 1.0);
  auto sums = [&](double inlier_ratio, double rms_m) {
    Reduction r{};
    r[28] = static_cast<float>(std::round(inlier_ratio * pixels));
    r[0] = static_cast<float>(rms_m * rms_m * r[28]);
    return r;
  };
  struct Case {
    double ratio, rms_m;
    bool tracked;
  };
  for (const Case c : {Case{0.9, 0.005, true}, Case{0.16, 0.019, true}, Case{0.14, 0.005, false},
                       Case{0.0, 0.0, false}, Case{0.9, 0.021, false}, Case{0.01, 0.5, false}}) {
    Eigen::Matrix4d pose = new_pose;
    EXPECT_EQ(kfusion::check_pose(pose, old_pose, sums(c.ratio, c.rms_m), w, h, config), c.tracked)
        << "inliers " << c.ratio << ", residual " << c.rms_m << " m";
    EXPECT_EQ(pose, c.tracked ? new_pose : old_pose);
  }
}

// ---- ICP end to end on an analytic scene ----

// The corner of a room: the planes x = 0, y = 0 and z = 0 bounding the positive octant, seen
// from inside it. Rendered exactly, so at the true pose every residual is zero.
Eigen::Matrix4d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 1>(0, 0) = x;
  m.block<3, 1>(0, 1) = y;
  m.block<3, 1>(0, 2) = z;
  m.block<3, 1>(0, 3) = eye;
  return m;
}

// Vertex and normal maps of the corner from `pose`, in the world frame or the camera's.
Maps render_corner(const Eigen::Matrix4d& pose, const CameraK& k, std::uint32_t w, std::uint32_t h,
                   bool world_frame) {
  Maps maps(w, h);
  const Eigen::Matrix3d R = pose.topLeftCorner<3, 3>();
  const Eigen::Vector3d origin = pose.topRightCorner<3, 1>();
  const double room_m = 4.0, max_depth_m = 5.0;
  for (std::uint32_t y = 0; y < h; ++y) {
    for (std::uint32_t x = 0; x < w; ++x) {
      const std::size_t i = std::size_t{y} * w + x;
      const Eigen::Vector3d ray_camera((x - k.cx) / k.fx, (y - k.cy) / k.fy, 1.0);
      const Eigen::Vector3d ray = R * ray_camera;
      double best = max_depth_m;
      int best_axis = -1;
      for (int a = 0; a < 3; ++a) {
        if (ray(a) >= 0) {
          continue;
        }
        const double t = -origin(a) / ray(a);
        const Eigen::Vector3d hit = origin + t * ray;
        const bool on_wall = (hit.array() >= -1e-9).all() && (hit.array() <= room_m).all();
        if (on_wall && t < best) {
          best = t;
          best_axis = a;
        }
      }
      if (best_axis < 0) {
        maps.vertex[i] = glm::vec4(0.0f);
        maps.normal[i] = invalid_normal();
        continue;
      }
      const Eigen::Vector3d n_world = Eigen::Vector3d::Unit(best_axis);
      if (world_frame) {
        maps.vertex[i] = to_vec4(origin + best * ray);
        maps.normal[i] = to_vec4(n_world);
      } else {
        maps.vertex[i] = to_vec4(best * ray_camera);
        maps.normal[i] = to_vec4(R.transpose() * n_world);
      }
    }
  }
  return maps;
}

double rotation_angle_deg(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  const Eigen::Matrix3d r = a.topLeftCorner<3, 3>().transpose() * b.topLeftCorner<3, 3>();
  return Eigen::AngleAxisd(r).angle() * 180.0 / kPi;
}

struct IcpScene {
  CameraK k{120.0f, 120.0f, 80.0f, 60.0f};  // SLAMBench's camera at 160x120
  std::uint32_t width = 160, height = 120;
  Eigen::Matrix4d raycast_pose, true_pose;
};

IcpScene corner_scene(std::mt19937& rng, double motion_scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  IcpScene s;
  s.raycast_pose =
      look_at({1.7 + 0.2 * u(rng), 1.5 + 0.2 * u(rng), 1.4 + 0.1 * u(rng)}, {0.3, 0.3, 0.3});
  // At motion_scale 1, a few centimetres and degrees: translation 3-4 cm, rotation 2-3 degrees
  // about a random axis.
  Twist motion;
  motion.head<3>() = motion_scale * (0.03 + 0.01 * std::abs(u(rng))) * random_unit(rng);
  motion.tail<3>() = motion_scale * (2.0 + std::abs(u(rng))) * kPi / 180.0 * random_unit(rng);
  s.true_pose = s.raycast_pose * util::se3_exp(motion).matrix();
  return s;
}

// The input pyramid from the true pose, as SLAMBench's levels: size and camera halved per level.
struct Pyramid {
  std::vector<Maps> maps;
  std::vector<vk::Buffer> vertex, normal;
  std::vector<kfusion::TrackLevelInput> levels;
};

Pyramid upload_pyramid(vk::Context& context, const IcpScene& s, double valid_fraction) {
  Pyramid p;
  for (int l = 0; l < 3; ++l) {
    const float scale = 1.0f / static_cast<float>(1 << l);
    const CameraK k{s.k.fx * scale, s.k.fy * scale, s.k.cx * scale, s.k.cy * scale};
    Maps m = render_corner(s.true_pose, k, s.width >> l, s.height >> l, false);
    // Keep only a centred window holding valid_fraction of the pixels.
    const double side = std::sqrt(valid_fraction);
    for (std::uint32_t y = 0; y < m.height; ++y) {
      for (std::uint32_t x = 0; x < m.width; ++x) {
        const bool inside = std::abs(x + 0.5 - m.width / 2.0) < side * m.width / 2.0 &&
                            std::abs(y + 0.5 - m.height / 2.0) < side * m.height / 2.0;
        if (!inside) {
          m.vertex[std::size_t{y} * m.width + x] = glm::vec4(0.0f);
          m.normal[std::size_t{y} * m.width + x] = invalid_normal();
        }
      }
    }
    p.maps.push_back(std::move(m));
  }
  for (const Maps& m : p.maps) {
    p.vertex.push_back(upload_map(context, "input vertex", m.vertex));
    p.normal.push_back(upload_map(context, "input normal", m.normal));
  }
  for (std::size_t l = 0; l < p.maps.size(); ++l) {
    p.levels.push_back({&p.vertex[l], &p.normal[l], p.maps[l].width, p.maps[l].height});
  }
  return p;
}

// GPU track + reduce with the host's update_pose recovers a pose moved by a few centimetres and
// degrees from the reference maps' pose, and check_pose accepts it.
TEST(KfusionTracking, IcpRecoversAPerturbedPoseOnABoxCorner) {
  vk::Context& context = test::context();
  std::mt19937 rng(vkslam::test::fresh_seed());
  for (int trial = 0; trial < 2; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const IcpScene s = corner_scene(rng, 1.0);
    const Maps ref = render_corner(s.raycast_pose, s.k, s.width, s.height, true);
    vk::Buffer ref_vertex = upload_map(context, "reference vertex", ref.vertex);
    vk::Buffer ref_normal = upload_map(context, "reference normal", ref.normal);
    const Pyramid pyramid = upload_pyramid(context, s, 1.0);

    kfusion::IcpTracker tracker(context, pyramid.levels, ref_vertex, ref_normal);
    tracker.poison_outputs(0x7FC00000u);
    Eigen::Matrix4d pose = s.raycast_pose;  // SLAMBench starts from the previous frame's pose
    ASSERT_GT((pose.topRightCorner<3, 1>() - s.true_pose.topRightCorner<3, 1>()).norm(), 0.02);
    const kfusion::TrackingOutcome outcome = tracker.track(pose, s.raycast_pose, s.k);

    EXPECT_TRUE(outcome.tracked);
    const double translation_error_m =
        (pose.topRightCorner<3, 1>() - s.true_pose.topRightCorner<3, 1>()).norm();
    EXPECT_LT(translation_error_m, 1e-3);
    EXPECT_LT(rotation_angle_deg(pose, s.true_pose), 0.05);
    // Most of the image sees the corner from both poses.
    EXPECT_GT(outcome.reduction[28], 0.5f * s.width * s.height);

    // Every level-0 row was written with a known code.
    const auto rows = tracker.track_data(0).download_as<TrackData>(std::size_t{s.width} * s.height);
    for (const TrackData& row : rows) {
      ASSERT_TRUE(row.result == 1 || (row.result <= -1 && row.result >= -5)) << row.result;
    }
    const auto timings = tracker.graph(0).timings();
    ASSERT_EQ(timings.size(), 3u);
    EXPECT_GE(timings[0].runs, 1u);
  }
}

// With 6% of the pixels valid ICP still runs, but checkPose rejects the frame on its inlier
// ratio (under 0.15) and restores the old pose. A small motion (a centimetre, under a degree),
// so that the window matches from the start: with a few degrees, a window on a far, oblique wall
// may start with every point beyond the distance threshold.
TEST(KfusionTracking, IcpRejectsAFrameWithTooFewInliers) {
  vk::Context& context = test::context();
  std::mt19937 rng(vkslam::test::fresh_seed());
  const IcpScene s = corner_scene(rng, 0.3);
  const Maps ref = render_corner(s.raycast_pose, s.k, s.width, s.height, true);
  vk::Buffer ref_vertex = upload_map(context, "reference vertex", ref.vertex);
  vk::Buffer ref_normal = upload_map(context, "reference normal", ref.normal);
  const Pyramid pyramid = upload_pyramid(context, s, 0.06);

  kfusion::IcpTracker tracker(context, pyramid.levels, ref_vertex, ref_normal);
  Eigen::Matrix4d pose = s.raycast_pose;
  const kfusion::TrackingOutcome outcome = tracker.track(pose, s.raycast_pose, s.k);
  EXPECT_FALSE(outcome.tracked);
  EXPECT_EQ(pose, s.raycast_pose);
  const float inliers = outcome.reduction[28];
  EXPECT_GT(inliers, 0.0f) << "nothing matched: the test would pass for the wrong reason";
  EXPECT_LT(inliers, 0.15f * s.width * s.height);
  EXPECT_LT(std::sqrt(outcome.reduction[0] / inliers), 0.02) << "rejected for its residual";
}

TEST(KfusionTracking, TrackerRejectsMismatchedLevels) {
  vk::Context& context = test::context();
  vk::Buffer small(context, "small", 16 * 10, vk::Tier::Dram);
  vk::Buffer map(context, "map", 16 * 80 * 60, vk::Tier::Dram);
  const kfusion::TrackLevelInput level{&map, &map, 80, 60};
  const kfusion::TrackLevelInput levels[] = {level, level, level};
  EXPECT_THROW({ kfusion::IcpTracker two_levels(context, std::span(levels, 2), map, map); }, Error);
  EXPECT_THROW({ kfusion::IcpTracker small_reference(context, levels, small, map); }, Error);
}

}  // namespace
}  // namespace vkslam
