#include "pipelines/fastslam/reference.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace vkslam::fastslam::reference {
namespace {

using Mat2 = Eigen::Matrix2d;
using Mat3 = Eigen::Matrix3d;
using Mat23 = Eigen::Matrix<double, 2, 3>;
using Mat32 = Eigen::Matrix<double, 3, 2>;
using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

constexpr double kPi = std::numbers::pi;

std::uint32_t hash3(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  return pcg_hash(a ^ pcg_hash(b ^ pcg_hash(c)));
}

double wrap_angle(double a) {
  return a - 2.0 * kPi * std::floor((a + kPi) / (2.0 * kPi));
}

Mat3 pose_covariance(const PoseCovariance& c) {
  const auto& v = c.v;
  Mat3 m;
  m << v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5];
  return m;
}

Mat3 landmark_covariance(const Landmark& l) {
  Mat3 m;
  m << l.c00, l.c01, l.c02, l.c01, l.c11, l.c12, l.c02, l.c12, l.c22;
  return m;
}

void set_landmark_covariance(Landmark& l, const Mat3& m) {
  l.c00 = float(m(0, 0));
  l.c01 = float(0.5 * (m(0, 1) + m(1, 0)));
  l.c02 = float(0.5 * (m(0, 2) + m(2, 0)));
  l.c11 = float(m(1, 1));
  l.c12 = float(0.5 * (m(1, 2) + m(2, 1)));
  l.c22 = float(m(2, 2));
}

Mat23 gs_of(const Projection& pr) {
  Mat23 g;
  g << pr.gs[0][0], pr.gs[0][1], pr.gs[0][2], pr.gs[1][0], pr.gs[1][1], pr.gs[1][2];
  return g;
}
Mat23 gl_of(const Projection& pr) {
  Mat23 g;
  g << pr.gl[0][0], pr.gl[0][1], pr.gl[0][2], pr.gl[1][0], pr.gl[1][1], pr.gl[1][2];
  return g;
}

}  // namespace

std::uint32_t pcg_hash(std::uint32_t v) {
  const std::uint32_t state = v * 747796405u + 2891336453u;
  const std::uint32_t word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
  return (word >> 22u) ^ word;
}

// The uniforms are the definition of the random stream, so they are computed with the shader's
// float roundings; everything they feed is double. In double, a table draw near 0 differed from
// the shader's by the float sum's rounding (2e-7), which Box-Muller's log turned into 0.02 of a
// standard deviation.
double counter_uniform(const FilterParams& p, std::uint32_t step, std::uint32_t particle,
                       std::uint32_t draw) {
  const std::uint32_t h = hash3(p.seed ^ (step * 0x9E3779B9u), particle, draw);
  // h >> 8 has 24 bits, so adding the half rounds to float at and above 2^23, as it does there.
  return double(float(double(h >> 8u) + 0.5)) / 16777216.0;
}

double table_uniform(const FilterParams& p, std::uint32_t particle, std::uint32_t draw) {
  const std::uint32_t i = (particle + 7u * draw) % kNoiseTableSize;
  const std::uint32_t j = (particle / kNoiseTableSize + 13u * draw + 1u) % kNoiseTableSize;
  const float g = float(particle % 4096u) * 0.61803398875f;
  const float golden = g - std::floor(g);
  const float s = p.noise_table[i] + p.noise_table[j] + golden;
  return std::clamp(double(s - std::floor(s)), 1.0 / 16777216.0, 1.0 - 1.0 / 16777216.0);
}

double box_muller(double e1, double e2) {
  return std::sqrt(-2.0 * std::log(e1)) * std::cos(2.0 * kPi * e2);
}

Projection project(const FilterParams& p, double x, double y, double yaw, const Landmark& lm) {
  Projection pr;
  const double th = lm.theta, ph = lm.phi, rho = lm.rho;
  const double cph = std::cos(ph), sph = std::sin(ph), cth = std::cos(th), sth = std::sin(th);
  const Vec3 m(cph * cth, cph * sth, sph);
  const Vec3 delta(lm.x0 - x, lm.y0 - y, 0.0);
  const Vec3 d = rho * delta + m;
  const double c = std::cos(yaw), s = std::sin(yaw);
  Mat3 rcw;
  rcw << s, -c, 0, 0, 0, -1, c, s, 0;
  const Vec3 dc = rcw * d;
  if (dc.z() < 1e-3) {
    return pr;
  }
  pr.visible = true;
  const double iz = 1.0 / dc.z();
  pr.u = p.cx + p.fx * dc.x() * iz;
  pr.v = p.cy + p.fy * dc.y() * iz;
  Mat23 duv;
  duv << p.fx * iz, 0, -p.fx * dc.x() * iz * iz, 0, p.fy * iz, -p.fy * dc.y() * iz * iz;
  Mat3 drcw;  // d Rcw / d yaw
  drcw << c, s, 0, 0, 0, 0, -s, c, 0;
  Mat3 dd_pose;
  dd_pose.col(0) = rcw * Vec3(-rho, 0, 0);
  dd_pose.col(1) = rcw * Vec3(0, -rho, 0);
  dd_pose.col(2) = drcw * d;
  Mat3 dd_lm;
  dd_lm.col(0) = rcw * Vec3(-cph * sth, cph * cth, 0);
  dd_lm.col(1) = rcw * Vec3(-sph * cth, -sph * sth, cph);
  dd_lm.col(2) = rcw * delta;
  const Mat23 gs = duv * dd_pose, gl = duv * dd_lm;
  for (int r = 0; r < 2; ++r) {
    for (int k = 0; k < 3; ++k) {
      pr.gs[r][k] = gs(r, k);
      pr.gl[r][k] = gl(r, k);
    }
  }
  return pr;
}

void predict(const FilterParams& p, std::vector<Pose>& poses,
             std::vector<PoseCovariance>& covariances) {
  covariances.resize(poses.size());
  for (std::uint32_t i = 0; i < p.particles; ++i) {
    double e[4];
    for (std::uint32_t k = 0; k < 4; ++k) {
      e[k] = p.noise_mode == std::uint32_t(NoiseMode::Counter) ? counter_uniform(p, p.step, i, k)
                                                               : table_uniform(p, i, k);
    }
    const double nl = p.encoder_left + 4.0 * box_muller(e[0], e[1]) * p.slip_ticks;
    const double nr = p.encoder_right + 4.0 * box_muller(e[2], e[3]) * p.slip_ticks;
    const double dl = nl * p.metres_per_tick, dr = nr * p.metres_per_tick;
    const double b = p.wheel_base_m;
    Pose& q = poses[i];
    const double d = 0.5 * (dl + dr);
    const double alpha = q.yaw + 0.5 * (dr - dl) / b;
    const double ca = std::cos(alpha), sa = std::sin(alpha);
    q.x = float(q.x + d * ca);
    q.y = float(q.y + d * sa);
    q.yaw = float(wrap_angle(q.yaw + (dr - dl) / b));
    const double sigma = 4.0 * double(p.slip_ticks) * p.metres_per_tick;
    const Vec3 jl(0.5 * ca + d * sa / (2 * b), 0.5 * sa - d * ca / (2 * b), -1.0 / b);
    const Vec3 jr(0.5 * ca - d * sa / (2 * b), 0.5 * sa + d * ca / (2 * b), 1.0 / b);
    const Mat3 cov = sigma * sigma * (jl * jl.transpose() + jr * jr.transpose());
    const double f = p.pose_floor;
    covariances[i].v = {float(cov(0, 0) + f),
                        float(cov(0, 1)),
                        float(cov(0, 2)),
                        float(cov(1, 1) + f),
                        float(cov(1, 2)),
                        float(cov(2, 2) + f),
                        0.0f,
                        0.0f};
  }
}

void proposal(const FilterParams& p, std::span<const Observation> obs, State& s) {
  const double r = double(p.pixel_sigma) * p.pixel_sigma;
  for (std::uint32_t i = 0; i < p.particles; ++i) {
    Vec3 mu(s.poses[i].x, s.poses[i].y, s.poses[i].yaw);
    Mat3 sigma = pose_covariance(s.covariances[i]);
    bool any = false;
    for (std::uint32_t k = 0; k < p.observation_count; ++k) {
      const Observation& o = obs[k];
      if (o.is_new) {
        continue;
      }
      const Landmark& lm = s.map[std::size_t(i) * p.landmark_capacity + o.slot];
      if (lm.used == 0) {
        continue;
      }
      const Projection pr = project(p, mu.x(), mu.y(), mu.z(), lm);
      if (!pr.visible) {
        continue;
      }
      const Mat23 gs = gs_of(pr), gl = gl_of(pr);
      const Mat2 sm = gs * sigma * gs.transpose() + gl * landmark_covariance(lm) * gl.transpose() +
                      r * Mat2::Identity();
      const Mat32 gain = sigma * gs.transpose() * sm.inverse();
      mu += gain * (Vec2(o.u, o.v) - Vec2(pr.u, pr.v));
      mu.z() = wrap_angle(mu.z());
      sigma -= gain * gs * sigma;
      sigma = (0.5 * (sigma + sigma.transpose())).eval();
      any = true;
    }
    if (!any) {
      continue;
    }
    const double l00 = std::sqrt(std::max(sigma(0, 0), 0.0));
    const double l10 = l00 > 0 ? sigma(1, 0) / l00 : 0.0;
    const double l20 = l00 > 0 ? sigma(2, 0) / l00 : 0.0;
    const double l11 = std::sqrt(std::max(sigma(1, 1) - l10 * l10, 0.0));
    const double l21 = l11 > 0 ? (sigma(2, 1) - l20 * l10) / l11 : 0.0;
    const double l22 = std::sqrt(std::max(sigma(2, 2) - l20 * l20 - l21 * l21, 0.0));
    double n[3];
    for (std::uint32_t k = 0; k < 3; ++k) {
      n[k] = box_muller(counter_uniform(p, p.step, i, 4 + 2 * k),
                        counter_uniform(p, p.step, i, 5 + 2 * k));
    }
    Pose& q = s.poses[i];
    q.x = float(mu.x() + l00 * n[0]);
    q.y = float(mu.y() + l10 * n[0] + l11 * n[1]);
    q.yaw = float(wrap_angle(mu.z() + l20 * n[0] + l21 * n[1] + l22 * n[2]));
  }
}

void update(const FilterParams& p, std::span<const Observation> obs, State& s) {
  const double r = double(p.pixel_sigma) * p.pixel_sigma;
  for (std::uint32_t i = 0; i < p.particles; ++i) {
    Pose& q = s.poses[i];
    const Mat3 pc = pose_covariance(s.covariances[i]);
    double log_w = q.log_weight;
    for (std::uint32_t k = 0; k < p.observation_count; ++k) {
      const Observation& o = obs[k];
      if (o.is_new) {
        continue;
      }
      Landmark& lm = s.map[std::size_t(i) * p.landmark_capacity + o.slot];
      if (lm.used == 0) {
        continue;
      }
      const Projection pr = project(p, q.x, q.y, q.yaw, lm);
      if (!pr.visible) {
        log_w -= 0.5 * p.gate;
        continue;
      }
      const Mat23 gs = gs_of(pr), gl = gl_of(pr);
      Mat3 cl = landmark_covariance(lm);
      const Mat2 zc = gl * cl * gl.transpose() + r * Mat2::Identity();
      const Mat2 lc = gs * pc * gs.transpose() + zc;
      const Vec2 innovation = Vec2(o.u, o.v) - Vec2(pr.u, pr.v);
      const double m2 = innovation.dot(lc.inverse() * innovation);
      log_w -=
          0.5 * std::min(m2, double(p.gate)) + 0.5 * std::log(4 * kPi * kPi * lc.determinant());
      const Mat32 gain = cl * gl.transpose() * zc.inverse();
      const Vec3 x = Vec3(lm.theta, lm.phi, lm.rho) + gain * innovation;
      cl -= gain * gl * cl;
      lm.theta = float(x.x());
      lm.phi = float(x.y());
      lm.rho = float(x.z());
      set_landmark_covariance(lm, cl);
    }
    q.log_weight = float(log_w);
  }
}

void initialize(const FilterParams& p, std::span<const Observation> obs, State& s) {
  const double r = double(p.pixel_sigma) * p.pixel_sigma;
  for (std::uint32_t i = 0; i < p.particles; ++i) {
    const Pose& q = s.poses[i];
    const double yaw_variance = s.covariances[i].v[5];
    for (std::uint32_t k = 0; k < p.observation_count; ++k) {
      const Observation& o = obs[k];
      if (!o.is_new) {
        continue;
      }
      const double xn = (o.u - p.cx) / p.fx, yn = (o.v - p.cy) / p.fy;
      const double rr = 1 + xn * xn, rn = std::sqrt(rr), qq = rr + yn * yn;
      const double dth_du = -1.0 / (p.fx * rr);
      const double dph_du = yn * xn / (rn * qq) / p.fx;
      const double dph_dv = -rn / qq / p.fy;
      Landmark lm;
      lm.x0 = q.x;
      lm.y0 = q.y;
      lm.theta = float(wrap_angle(q.yaw - std::atan(xn)));
      lm.phi = float(std::atan2(-yn, rn));
      lm.rho = p.rho_init;
      lm.c00 = float(r * dth_du * dth_du + yaw_variance);
      lm.c01 = float(r * dth_du * dph_du);
      lm.c11 = float(r * (dph_du * dph_du + dph_dv * dph_dv));
      lm.c22 = p.rho_sigma * p.rho_sigma;
      lm.used = 1;
      s.map[std::size_t(i) * p.landmark_capacity + o.slot] = lm;
    }
  }
}

std::vector<PartialSum> partial_sums(std::span<const Pose> poses, std::uint32_t subtasks) {
  std::vector<PartialSum> out(subtasks);
  const std::size_t n = poses.size();
  for (std::uint32_t k = 0; k < subtasks; ++k) {
    double m = -3.0e38;
    std::uint32_t best = k;
    for (std::size_t i = k; i < n; i += subtasks) {
      if (poses[i].log_weight > m) {
        m = poses[i].log_weight;
        best = std::uint32_t(i);
      }
    }
    double s1 = 0, s2 = 0;
    for (std::size_t i = k; i < n; i += subtasks) {
      const double e = std::exp(double(poses[i].log_weight) - m);
      s1 += e;
      s2 += e * e;
    }
    out[k] = {float(m), float(s1), float(s2), best};
  }
  return out;
}

WeightSummary direct_weight_summary(std::span<const Pose> poses) {
  WeightSummary s;
  s.max_log_weight = -3.0e38;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (poses[i].log_weight > s.max_log_weight) {
      s.max_log_weight = poses[i].log_weight;
      s.best = std::uint32_t(i);
    }
  }
  for (const Pose& q : poses) {
    const double e = std::exp(double(q.log_weight) - s.max_log_weight);
    s.total += e;
    s.total_squares += e * e;
  }
  s.n_eff = s.total * s.total / s.total_squares;
  return s;
}

std::vector<std::uint32_t> systematic_resample(std::span<const Pose> poses, float max_log_weight,
                                               float offset) {
  const std::size_t n = poses.size();
  std::vector<double> cumulative(n);
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sum += std::exp(double(poses[i].log_weight) - double(max_log_weight));
    cumulative[i] = sum;
  }
  std::vector<std::uint32_t> ancestors(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double target = (double(i) + double(offset)) * sum / double(n);
    const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), target);
    ancestors[i] = std::uint32_t(std::min<std::ptrdiff_t>(it - cumulative.begin(), n - 1));
  }
  return ancestors;
}

}  // namespace vkslam::fastslam::reference
