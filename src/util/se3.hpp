#pragma once
// SE(3) on the host, in double: the exponential of a twist and the cross-product matrix. The
// twist is (translation, rotation), TooN's SE3 order, which KinectFusion's ICP and the feature
// odometry's pose refinement both linearise in.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vkslam::util {

using Twist = Eigen::Matrix<double, 6, 1>;  // (v: metres, w: radians)

// [v]x: skew(v) * u == v.cross(u).
Eigen::Matrix3d skew(const Eigen::Vector3d& v);

// exp of the twist (v, w): [R V v; 0 1] with Rodrigues' R and
// V = I + (1 - cos t) / t^2 [w]x + (t - sin t) / t^3 [w]x^2, t = |w|.
Eigen::Isometry3d se3_exp(const Twist& twist);

}  // namespace vkslam::util
