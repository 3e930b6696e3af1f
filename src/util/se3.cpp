#include "util/se3.hpp"

#include <cmath>

namespace vkslam::util {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

Eigen::Isometry3d se3_exp(const Twist& twist) {
  const Eigen::Vector3d v = twist.head<3>();
  const Eigen::Vector3d w = twist.tail<3>();
  const double theta2 = w.squaredNorm();
  double a = 0, b = 0, c = 0;  // sin t / t, (1 - cos t) / t^2, (t - sin t) / t^3
  if (theta2 < 1e-6) {
    // Taylor series; the first term left out is below 1e-22 here, where the closed forms lose
    // digits to cancellation.
    a = 1.0 - theta2 / 6.0 * (1.0 - theta2 / 20.0);
    b = 0.5 - theta2 / 24.0 * (1.0 - theta2 / 30.0);
    c = 1.0 / 6.0 - theta2 / 120.0 * (1.0 - theta2 / 42.0);
  } else {
    const double theta = std::sqrt(theta2);
    a = std::sin(theta) / theta;
    b = (1.0 - std::cos(theta)) / theta2;
    c = (theta - std::sin(theta)) / (theta2 * theta);
  }
  const Eigen::Matrix3d W = skew(w);
  const Eigen::Matrix3d W2 = W * W;
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  m.linear() = Eigen::Matrix3d::Identity() + a * W + b * W2;
  m.translation() = (Eigen::Matrix3d::Identity() + b * W + c * W2) * v;
  return m;
}

}  // namespace vkslam::util
