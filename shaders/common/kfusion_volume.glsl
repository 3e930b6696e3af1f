// The TSDF volume as SLAMBench's Volume reads it (kernels of shaders/kfusion/): voxel access,
// trilinear interpolation with the half-voxel offset (voxel i's centre is (i + 0.5) * voxel size),
// the gradient, and the ray march of raycastKernel. src/pipelines/kfusion/volume_reference.cpp
// is the same in double precision.
//
// The including shader declares, before the #include:
//   layout(constant_id = 0) const uint RESOLUTION;  voxels per side
//   layout(constant_id = 1) const float SIZE_M;     metres per side
//   a buffer with `uint voxels[]` (types.hpp's encoding: int16 tsdf low, uint16 weight high)
// and a buffer with `int brick_free[]`: per brick of BRICK^3 voxels, 1 only if every voxel of its
// region (the brick and the voxel after it on each axis) holds BRICK_FREE_UNITS or more (volume.hpp).
#ifndef VKSLAM_KFUSION_VOLUME_GLSL
#define VKSLAM_KFUSION_VOLUME_GLSL

const float TSDF_SCALE = 32766.0;
const float INVALID_NORMAL = -2.0;
const uint BRICK = 8u;  // voxels per brick side
// A sample whose eight voxels all hold at least this many units has f >= 26215 / 32766 = 0.80006,
// which is >= 0.8 with a margin of 500 float roundings.
const int BRICK_FREE_UNITS = 26215;

// The tsdf field of a voxel as the stored int16, not yet divided by TSDF_SCALE.
float voxel_tsdf_units(uint voxel) { return float(int(voxel << 16u) >> 16); }
float voxel_weight(uint voxel) { return float(voxel >> 16u); }

uint voxel_at(int x, int y, int z) {
  return voxels[uint(x) + (uint(y) + uint(z) * RESOLUTION) * RESOLUTION];
}

// Position in metres to voxel coordinates, where voxel i's centre is at i.
vec3 voxel_coordinates(vec3 position_m) { return position_m * (float(RESOLUTION) / SIZE_M) - 0.5; }

// Trilinear interpolation at voxel coordinates `scaled`. Indices are clamped to the volume as
// SLAMBench clamps them (max(base, 0), min(base + 1, R - 1)); the lower clamp of base + 1 and the
// upper of base only guard points outside the volume.
float volume_interp_scaled(vec3 scaled) {
  const int last = int(RESOLUTION) - 1;
  vec3 base_f = floor(scaled);
  vec3 f = scaled - base_f;
  ivec3 base = ivec3(base_f);
  ivec3 lo = clamp(base, ivec3(0), ivec3(last));
  ivec3 hi = clamp(base + 1, ivec3(0), ivec3(last));
  uint r = RESOLUTION;
  uint i = uint(lo.x) + (uint(lo.y) + uint(lo.z) * r) * r;
  uint dx = uint(hi.x - lo.x), dy = uint(hi.y - lo.y) * r, dz = uint(hi.z - lo.z) * r * r;
  float c000 = voxel_tsdf_units(voxels[i]);
  float c100 = voxel_tsdf_units(voxels[i + dx]);
  float c010 = voxel_tsdf_units(voxels[i + dy]);
  float c110 = voxel_tsdf_units(voxels[i + dy + dx]);
  i += dz;
  float c001 = voxel_tsdf_units(voxels[i]);
  float c101 = voxel_tsdf_units(voxels[i + dx]);
  float c011 = voxel_tsdf_units(voxels[i + dy]);
  float c111 = voxel_tsdf_units(voxels[i + dy + dx]);
  float c00 = mix(c000, c100, f.x), c10 = mix(c010, c110, f.x);
  float c01 = mix(c001, c101, f.x), c11 = mix(c011, c111, f.x);
  return mix(mix(c00, c10, f.y), mix(c01, c11, f.y), f.z) * (1.0 / TSDF_SCALE);
}

float volume_interp(vec3 position_m) { return volume_interp_scaled(voxel_coordinates(position_m)); }

// SLAMBench's Volume::grad: central differences two voxels wide, trilinearly interpolated, in
// tsdf units per metre times voxel size / 2 (only its direction is used). Its 48 reads touch 32
// distinct voxels: each is read once.
vec3 volume_grad(vec3 position_m) {
  const int last = int(RESOLUTION) - 1;
  vec3 scaled = voxel_coordinates(position_m);
  vec3 base_f = floor(scaled);
  vec3 f = scaled - base_f;
  ivec3 base = ivec3(base_f);
  // Per axis the samples base - 1, base, base + 1, base + 2, clamped (lower_lower, lower,
  // upper, upper_upper); the cell's corners are the middle two.
  ivec3 a0 = clamp(base - 1, ivec3(0), ivec3(last));
  ivec3 a1 = clamp(base, ivec3(0), ivec3(last));
  ivec3 a2 = clamp(base + 1, ivec3(0), ivec3(last));
  ivec3 a3 = clamp(base + 2, ivec3(0), ivec3(last));
  // c[y][z] rows along x at the cell's y and z, and likewise columns along y and z.
  float xr[4][2][2], yr[4][2][2], zr[4][2][2];
  for (int j = 0; j < 2; ++j) {
    for (int k = 0; k < 2; ++k) {
      int yj = j == 0 ? a1.y : a2.y, zk = k == 0 ? a1.z : a2.z;
      int xj = j == 0 ? a1.x : a2.x;
      xr[0][j][k] = voxel_tsdf_units(voxel_at(a0.x, yj, zk));
      xr[1][j][k] = voxel_tsdf_units(voxel_at(a1.x, yj, zk));
      xr[2][j][k] = voxel_tsdf_units(voxel_at(a2.x, yj, zk));
      xr[3][j][k] = voxel_tsdf_units(voxel_at(a3.x, yj, zk));
      yr[0][j][k] = voxel_tsdf_units(voxel_at(xj, a0.y, zk));
      yr[3][j][k] = voxel_tsdf_units(voxel_at(xj, a3.y, zk));
      int yk = k == 0 ? a1.y : a2.y;
      zr[0][j][k] = voxel_tsdf_units(voxel_at(xj, yk, a0.z));
      zr[3][j][k] = voxel_tsdf_units(voxel_at(xj, yk, a3.z));
    }
  }
  // The cell's corners, shared by all three: c(x, y, z) = xr[1 + x][y][z].
  for (int i = 0; i < 2; ++i) {
    for (int k = 0; k < 2; ++k) {
      yr[1][i][k] = xr[1 + i][0][k];
      yr[2][i][k] = xr[1 + i][1][k];
      zr[1][i][k] = xr[1 + i][k][0];
      zr[2][i][k] = xr[1 + i][k][1];
    }
  }
  // d/dx at (y, z) in {0, 1}^2: mix(c(u) - c(lm), c(up) - c(l), f.x); likewise for y and z, whose
  // x is the cell's lower or upper corner (index i) and the interpolation runs over x.
  float gx[2][2], gy[2][2], gz[2][2];
  for (int j = 0; j < 2; ++j) {
    for (int k = 0; k < 2; ++k) {
      gx[j][k] = mix(xr[2][j][k] - xr[0][j][k], xr[3][j][k] - xr[1][j][k], f.x);
    }
  }
  // gy[y corner][z], gz[y][z corner]: interpolated over x first.
  for (int k = 0; k < 2; ++k) {
    gy[0][k] = mix(yr[2][0][k] - yr[0][0][k], yr[2][1][k] - yr[0][1][k], f.x);
    gy[1][k] = mix(yr[3][0][k] - yr[1][0][k], yr[3][1][k] - yr[1][1][k], f.x);
  }
  for (int j = 0; j < 2; ++j) {
    gz[j][0] = mix(zr[2][0][j] - zr[0][0][j], zr[2][1][j] - zr[0][1][j], f.x);
    gz[j][1] = mix(zr[3][0][j] - zr[1][0][j], zr[3][1][j] - zr[1][1][j], f.x);
  }
  vec3 g;
  g.x = mix(mix(gx[0][0], gx[1][0], f.y), mix(gx[0][1], gx[1][1], f.y), f.z);
  g.y = mix(mix(gy[0][0], gy[1][0], f.y), mix(gy[0][1], gy[1][1], f.y), f.z);
  g.z = mix(mix(gz[0][0], gz[1][0], f.y), mix(gz[0][1], gz[1][1], f.y), f.z);
  return g * (SIZE_M / float(RESOLUTION) * 0.5 / TSDF_SCALE);
}

// Whether the sample at voxel coordinates `scaled` is known to be >= 0.8 from its brick. Its
// eight voxels lie in the brick of the lower corner and the voxel after it on each axis: the
// brick's region.
bool sample_free(vec3 scaled) {
  const int last = int(RESOLUTION) - 1;
  uvec3 b = uvec3(clamp(ivec3(floor(scaled)), ivec3(0), ivec3(last))) / BRICK;
  uint bricks = RESOLUTION / BRICK;
  return brick_free[b.x + (b.y + b.z * bricks) * bricks] != 0;
}

// A ray component of exactly 0 would make 0 * inf = NaN in the slab test.
vec3 safe_inverse(vec3 d) {
  const float tiny = 1e-20;
  return 1.0 / vec3(abs(d.x) < tiny ? (d.x < 0.0 ? -tiny : tiny) : d.x,
                    abs(d.y) < tiny ? (d.y < 0.0 ? -tiny : tiny) : d.y,
                    abs(d.z) < tiny ? (d.z < 0.0 ? -tiny : tiny) : d.z);
}

// SLAMBench's raycast: `direction` is the camera ray through the pixel with unit z in the camera,
// so t is depth along the camera's z axis. Walks from max(near, box entry) with largestep while
// the tsdf is >= 0.8, then with step, and refines the first sign change linearly. Returns
// t > 0 on a hit, 0 on a miss (also when the ray starts inside a surface, f < 0 at its start).
// SLAMBench's loop samples t_near twice (before and as its first iteration); this one does not,
// which visits the same points: the first step size is decided by the first sample.
float volume_raycast(vec3 origin, vec3 direction, float near_m, float far_m, float step_m,
                     float largestep_m) {
  vec3 inv = safe_inverse(direction);
  vec3 tbot = -inv * origin;
  vec3 ttop = inv * (vec3(SIZE_M) - origin);
  vec3 tmin = min(ttop, tbot);
  vec3 tmax = max(ttop, tbot);
  float t_near = max(max(max(tmin.x, tmin.y), tmin.z), near_m);
  float t_far = min(min(min(tmax.x, tmax.y), tmax.z), far_m);
  if (!(t_near < t_far)) {
    return 0.0;
  }
  // Samples at origin + direction * t, in voxel coordinates.
  vec3 scaled_origin = voxel_coordinates(origin);
  vec3 scaled_direction = direction * (float(RESOLUTION) / SIZE_M);
  float t = t_near;
  vec3 first = scaled_origin + scaled_direction * t;
  // The first sample too is read only where its brick is not free (`while` as below).
  float f_t = 1.0;  // stands for the unread f >= 0.8 of a free brick
  bool f_t_skipped = sample_free(first);
  bool read_first = !f_t_skipped;
  while (read_first) {
    read_first = false;
    f_t = volume_interp_scaled(first);
  }
  if (!(f_t > 0.0)) {
    return 0.0;
  }
  float stepsize = f_t < 0.8 ? step_m : largestep_m;
  float t_prev = t_near;
  t += stepsize;
  float f_tt = 0.0;
  // A sample its brick shows to be >= 0.8 changes nothing but f_t, which only the refinement
  // reads: it is skipped, and evaluated after all if the next sample is the crossing. The walk
  // visits the same points and returns the same t as without the bricks. llvmpipe runs both sides
  // of an if for all lanes and saves work only when every lane leaves a loop, so the skipping is
  // an inner loop: the eight voxel reads run once per sample some lane needs, not every sample.
  while (t < t_far) {
    vec3 scaled = scaled_origin + scaled_direction * t;
    while (t < t_far && sample_free(scaled)) {
      f_t_skipped = true;
      t_prev = t;
      t += stepsize;
      scaled = scaled_origin + scaled_direction * t;
    }
    if (!(t < t_far)) {
      break;
    }
    f_tt = volume_interp_scaled(scaled);
    if (f_tt < 0.0) {
      break;
    }
    if (f_tt < 0.8) {
      stepsize = step_m;
    }
    f_t = f_tt;
    f_t_skipped = false;
    t_prev = t;
    t += stepsize;
  }
  bool reread = f_tt < 0.0 && f_t_skipped;
  while (reread) {
    reread = false;
    f_t = volume_interp_scaled(scaled_origin + scaled_direction * t_prev);
  }
  return f_tt < 0.0 ? t + stepsize * f_tt / (f_t - f_tt) : 0.0;
}

#endif
