#version 450
#extension GL_EXT_control_flow_attributes : require
// Pyramidal Lucas-Kanade (Bouguet's iterative scheme, as cv::calcOpticalFlowPyrLK runs it), one
// workgroup per point, coarsest level first. At each level the window of WIN x WIN samples
// around the point in the previous frame, bilinearly interpolated, is read once: its values and
// gradients stay in the lanes' registers (each lane holds every LOCAL-th sample: the window is
// the kernel's on-chip buffer) and give the normal matrix G. Then up to MAX_ITERATIONS times the
// current frame is sampled at the moved window, the mismatch b = sum (J - I) grad I is reduced
// across the workgroup in shared memory, and the step -G^-1 b moves the point; it stops when the
// step is under EPSILON pixels, or halves the step and stops when it undoes the last one (an
// oscillation). A level whose G has a smaller eigenvalue than MIN_EIGEN (per sample of the
// window) is skipped, the estimate carried down; at level 0 that loses the point, as does a
// window that leaves the image by more than its size. Samples outside a level take its nearest
// edge pixel. Every lane computes the same step from the same reduced sums, so the loops and
// barriers are uniform across the workgroup.
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint WIDTH = 640;
layout(constant_id = 2) const uint HEIGHT = 480;
layout(constant_id = 3) const uint LEVELS = 4;
layout(constant_id = 4) const uint WIN = 21;
layout(constant_id = 5) const uint MAX_ITERATIONS = 30;
layout(constant_id = 6) const float EPSILON = 0.01;
layout(constant_id = 7) const float MIN_EIGEN = 0.1024;
layout(constant_id = 8) const uint PER_LANE = 7;  // ceil(WIN * WIN / LOCAL)

layout(std430, binding = 0) readonly buffer Previous { float previous[]; };
layout(std430, binding = 1) readonly buffer Gradients { vec2 gradients[]; };
layout(std430, binding = 2) readonly buffer Current { float current[]; };
layout(std430, binding = 3) readonly buffer Points {
  uint count;
  uint pad0, pad1, pad2;
  vec2 points[];
};
struct Track {
  vec2 position;
  uint found;
  float min_eigen;  // at level 0 (0 where it was not reached)
};
layout(std430, binding = 4) writeonly buffer Tracks { Track tracks[]; };

shared vec4 partial[gl_WorkGroupSize.x];

// Sums v over the workgroup (a power of two of lanes); every lane gets the same total.
vec4 workgroup_sum(vec4 v) {
  const uint lane = gl_LocalInvocationID.x;
  partial[lane] = v;
  barrier();
  for (uint stride = gl_WorkGroupSize.x / 2u; stride > 0u; stride >>= 1u) {
    if (lane < stride) {
      partial[lane] += partial[lane + stride];
    }
    barrier();
  }
  const vec4 total = partial[0];
  barrier();
  return total;
}

struct Level {
  int width;
  int height;
  uint offset;
};

Level level_at(uint l) {
  uint w = WIDTH, h = HEIGHT, offset = 0u;
  for (uint i = 0u; i < l; ++i) {
    offset += w * h;
    w = (w + 1u) / 2u;
    h = (h + 1u) / 2u;
  }
  return Level(int(w), int(h), offset);
}

uint index_at(Level level, int x, int y) {
  return level.offset + uint(clamp(y, 0, level.height - 1)) * uint(level.width) +
         uint(clamp(x, 0, level.width - 1));
}

vec4 weights(vec2 frac) {
  return vec4((1.0 - frac.x) * (1.0 - frac.y), frac.x * (1.0 - frac.y), (1.0 - frac.x) * frac.y,
              frac.x * frac.y);
}

float previous_at(Level level, ivec2 p, vec4 w) {
  return w.x * previous[index_at(level, p.x, p.y)] + w.y * previous[index_at(level, p.x + 1, p.y)] +
         w.z * previous[index_at(level, p.x, p.y + 1)] +
         w.w * previous[index_at(level, p.x + 1, p.y + 1)];
}

vec2 gradient_at(Level level, ivec2 p, vec4 w) {
  return w.x * gradients[index_at(level, p.x, p.y)] +
         w.y * gradients[index_at(level, p.x + 1, p.y)] +
         w.z * gradients[index_at(level, p.x, p.y + 1)] +
         w.w * gradients[index_at(level, p.x + 1, p.y + 1)];
}

float current_at(Level level, ivec2 p, vec4 w) {
  return w.x * current[index_at(level, p.x, p.y)] + w.y * current[index_at(level, p.x + 1, p.y)] +
         w.z * current[index_at(level, p.x, p.y + 1)] +
         w.w * current[index_at(level, p.x + 1, p.y + 1)];
}

bool outside(ivec2 corner, Level level) {
  return corner.x < -int(WIN) || corner.x >= level.width || corner.y < -int(WIN) ||
         corner.y >= level.height;
}

void main() {
  const uint point = gl_WorkGroupID.x;
  if (point >= count) {
    return;
  }
  const uint lane = gl_LocalInvocationID.x;
  const vec2 origin = points[point];
  const float half_win = float(WIN - 1u) * 0.5;
  const uint samples = WIN * WIN;
  vec2 estimate = vec2(0.0);  // where the point is in the current frame, at the level's scale
  bool found = true;
  float min_eigen_0 = 0.0;
  float window[PER_LANE];
  vec2 window_gradient[PER_LANE];
  for (int l = int(LEVELS) - 1; l >= 0; --l) {
    const Level level = level_at(uint(l));
    const vec2 at = origin * (1.0 / float(1u << uint(l)));
    estimate = l == int(LEVELS) - 1 ? at : estimate * 2.0;
    const vec2 corner = at - half_win;
    const ivec2 icorner = ivec2(floor(corner));
    if (outside(icorner, level)) {
      found = found && l > 0;
      continue;
    }
    const vec4 w = weights(corner - vec2(icorner));
    vec4 normal = vec4(0.0);  // G's xx, xy, yy
    [[unroll]] for (uint k = 0u; k < PER_LANE; ++k) {
      const uint s = lane + k * gl_WorkGroupSize.x;
      window[k] = 0.0;
      window_gradient[k] = vec2(0.0);
      if (s < samples) {
        const ivec2 p = icorner + ivec2(int(s % WIN), int(s / WIN));
        window[k] = previous_at(level, p, w);
        const vec2 g = gradient_at(level, p, w);
        window_gradient[k] = g;
        normal += vec4(g.x * g.x, g.x * g.y, g.y * g.y, 0.0);
      }
    }
    normal = workgroup_sum(normal);
    const float a11 = normal.x, a12 = normal.y, a22 = normal.z;
    const float det = a11 * a22 - a12 * a12;
    const float min_eigen =
        (a11 + a22 - sqrt((a11 - a22) * (a11 - a22) + 4.0 * a12 * a12)) / (2.0 * float(samples));
    if (l == 0) {
      min_eigen_0 = min_eigen;
    }
    if (!(min_eigen >= MIN_EIGEN) || !(det > 0.0)) {
      found = found && l > 0;
      continue;
    }
    vec2 next = estimate - half_win;
    vec2 last_step = vec2(0.0);
    for (uint j = 0u; j < MAX_ITERATIONS; ++j) {
      const ivec2 inext = ivec2(floor(next));
      if (outside(inext, level)) {
        found = found && l > 0;
        break;
      }
      const vec4 wn = weights(next - vec2(inext));
      vec2 b = vec2(0.0);
      [[unroll]] for (uint k = 0u; k < PER_LANE; ++k) {
        const uint s = lane + k * gl_WorkGroupSize.x;
        if (s < samples) {
          const ivec2 p = inext + ivec2(int(s % WIN), int(s / WIN));
          b += (current_at(level, p, wn) - window[k]) * window_gradient[k];
        }
      }
      b = workgroup_sum(vec4(b, 0.0, 0.0)).xy;
      const vec2 step = vec2(a12 * b.y - a22 * b.x, a12 * b.x - a11 * b.y) / det;
      next += step;
      estimate = next + half_win;
      if (dot(step, step) <= EPSILON * EPSILON) {
        break;
      }
      if (j > 0u && abs(step.x + last_step.x) < 0.01 && abs(step.y + last_step.y) < 0.01) {
        estimate -= step * 0.5;
        break;
      }
      last_step = step;
    }
  }
  if (lane == 0u) {
    tracks[point] = Track(estimate, found ? 1u : 0u, min_eigen_0);
  }
}
