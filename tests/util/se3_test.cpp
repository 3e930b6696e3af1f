#include "util/se3.hpp"
#include "support/random.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>

namespace vkslam::test {
namespace {

using util::Twist;

Eigen::Vector3d random_unit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
}

// The 4x4 matrix of the twist (v, w) in the Lie algebra: [[w]x v; 0 0], written out here.
Eigen::Matrix4d twist_matrix(const Twist& x) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m.topLeftCorner<3, 3>() << 0, -x(5), x(4), x(5), 0, -x(3), -x(4), x(3), 0;
  m.topRightCorner<3, 1>() = x.head<3>();
  return m;
}

TEST(Se3, SkewIsTheCrossProduct) {
  const unsigned seed = vkslam::test::fresh_seed();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 2.0);
  for (int trial = 0; trial < 8; ++trial) {
    const Eigen::Vector3d v(n(rng), n(rng), n(rng)), u(n(rng), n(rng), n(rng));
    EXPECT_LT((util::skew(v) * u - v.cross(u)).norm(), 1e-14 * (1 + v.norm() * u.norm()));
    EXPECT_EQ(util::skew(v) + util::skew(v).transpose(), Eigen::Matrix3d::Zero());
  }
}

TEST(Se3, ExpMatchesTheClosedFormAndTheMatrixExponential) {
  // Rotation by theta about z with translation v: R = Rz(theta), t = V v with
  // V = [s/t -(1-c)/t 0; (1-c)/t s/t 0; 0 0 1].
  const double theta = 0.7;
  Twist x;
  x << 0.3, -0.2, 0.5, 0, 0, theta;
  const Eigen::Matrix4d m = util::se3_exp(x).matrix();
  Eigen::Matrix3d V;
  V << std::sin(theta) / theta, -(1 - std::cos(theta)) / theta, 0, (1 - std::cos(theta)) / theta,
      std::sin(theta) / theta, 0, 0, 0, 1;
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_LT((m.topLeftCorner<3, 3>() - Rz).norm(), 1e-14);
  EXPECT_LT((m.topRightCorner<3, 1>() - V * x.head<3>()).norm(), 1e-14);
  EXPECT_EQ(m.row(3), Eigen::RowVector4d(0, 0, 0, 1));

  // A pure translation.
  Twist t;
  t << 1, 2, 3, 0, 0, 0;
  EXPECT_LT((util::se3_exp(t).translation() - Eigen::Vector3d(1, 2, 3)).norm(), 1e-15);
  EXPECT_LT((util::se3_exp(t).linear() - Eigen::Matrix3d::Identity()).norm(), 1e-15);

  // Against Eigen's matrix exponential (Pade) of the twist matrix, across the switch from the
  // Taylor series to the closed forms at |w| = 1e-3 and up to |w| near pi. Both are accurate to
  // a few ulp of the entries (at most about 3).
  const unsigned seed = vkslam::test::fresh_seed();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  for (double angle : {0.0, 1e-9, 1e-5, 0.999e-3, 1.001e-3, 0.05, 1.0, 3.0}) {
    for (int trial = 0; trial < 4; ++trial) {
      Twist y;
      y.head<3>() = 2.0 * random_unit(rng);
      y.tail<3>() = angle * random_unit(rng);
      const Eigen::Matrix4d want = twist_matrix(y).exp();
      EXPECT_LT((util::se3_exp(y).matrix() - want).cwiseAbs().maxCoeff(), 1e-13)
          << "|w| = " << angle;
    }
  }
}

}  // namespace
}  // namespace vkslam::test
