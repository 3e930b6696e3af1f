#version 450
// integrate (SLAMBench's integrateKernel): fuses a depth map into the TSDF volume. Each voxel
// centre ((i + 0.5) * voxel size) goes to the camera; it is skipped if z < 0.0001 m, outside the
// image or where the depth is 0. sdf = (depth - z) * sqrt(1 + (x/z)^2 + (y/z)^2), the difference
// along the ray; where sdf > -mu, tsdf = min(1, sdf / mu) joins the running average and the weight
// grows by one up to max_weight.
//
// The seed's loop order z-x-y (its loop interchange, so the innermost loop walks one line of the
// volume with II=1): a workgroup holds 64 voxels along x of one z slice, and each invocation walks
// its y column. Lanes along x touch consecutive words at every step. The column's camera-space
// point is linear in y, so the five conditions of the frustum (z > 0.0001 and the four image
// edges) are linear inequalities in y: each invocation solves them for its y range instead of
// masking the voxels outside. The range is widened by one voxel each side against rounding, and
// the per-voxel tests stay, so exactly the voxels SLAMBench would update are updated.
//
// It also keeps the brick map raycast skips free space with (volume.hpp): a brick where it writes a
// voxel under BRICK_FREE_UNITS is marked occupied, once per column and brick.
#extension GL_GOOGLE_include_directive : require

layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;
layout(constant_id = 0) const uint RESOLUTION = 256;
layout(constant_id = 1) const float SIZE_M = 4.8;
layout(constant_id = 2) const uint WIDTH = 320;
layout(constant_id = 3) const uint HEIGHT = 240;
// Off only to measure what the clipping saves (every invocation then walks its whole column).
layout(constant_id = 4) const bool FRUSTUM_CLIP = true;
// Slices in dispatch order: slice z = (workgroup z * Z_STRIDE) mod RESOLUTION, Z_STRIDE coprime
// with RESOLUTION. lavapipe hands each thread a contiguous run of workgroups; in z order the
// slices behind the camera (no work) would all go to one thread and the far ones to the other.
layout(constant_id = 5) const uint Z_STRIDE = 1;

layout(std430, binding = 0) buffer VolumeBuffer { uint voxels[]; };
layout(std430, binding = 1) buffer BrickBuffer { int brick_free[]; };
layout(std430, binding = 2) readonly buffer DepthBuffer { float depth_m[]; };
layout(std430, binding = 3) readonly buffer ViewBuffer {
  mat4 world_from_camera;
  mat4 camera_from_world;
} view;

layout(push_constant) uniform Push {
  vec4 k;  // fx, fy, cx, cy
  float mu_m;
  float max_weight;
} pc;

#include "kfusion_volume.glsl"

const float NEAR_Z_M = 0.0001;

// Narrows [lo, hi] to the y where a + b * y >= 0.
void clip(float a, float b, inout float lo, inout float hi) {
  if (b > 0.0) {
    lo = max(lo, -a / b);
  } else if (b < 0.0) {
    hi = min(hi, -a / b);
  } else if (a < 0.0) {
    hi = -1.0;
  }
}

// Marks occupied (0) the bricks whose region (volume.hpp) holds voxel column (x, z) in y brick
// `by`: the column's own bricks and, on a brick's first voxel along x or z, the brick before it.
void mark_bricks(uint x, uint by, uint z) {
  uint bricks = RESOLUTION / BRICK;
  uint bx = x / BRICK, bz = z / BRICK;
  bool x_edge = x % BRICK == 0u && x > 0u, z_edge = z % BRICK == 0u && z > 0u;
  atomicMin(brick_free[bx + (by + bz * bricks) * bricks], 0);
  if (x_edge) {
    atomicMin(brick_free[bx - 1u + (by + bz * bricks) * bricks], 0);
  }
  if (z_edge) {
    atomicMin(brick_free[bx + (by + (bz - 1u) * bricks) * bricks], 0);
  }
  if (x_edge && z_edge) {
    atomicMin(brick_free[bx - 1u + (by + (bz - 1u) * bricks) * bricks], 0);
  }
}

void main() {
  uint x = gl_GlobalInvocationID.x;
  uint z = (gl_WorkGroupID.z * Z_STRIDE) % RESOLUTION;
  if (x >= RESOLUTION || z >= RESOLUTION) {
    return;
  }
  float voxel_m = SIZE_M / float(RESOLUTION);
  mat4 m = view.camera_from_world;
  vec3 origin = (m * vec4((float(x) + 0.5) * voxel_m, 0.5 * voxel_m, (float(z) + 0.5) * voxel_m,
                          1.0)).xyz;
  vec3 delta = m[1].xyz * voxel_m;  // camera-space step of one voxel along y

  float fx = pc.k.x, fy = pc.k.y, cx = pc.k.z, cy = pc.k.w;
  float lo = 0.0, hi = float(RESOLUTION - 1u);
  if (FRUSTUM_CLIP) {
    clip(origin.z - NEAR_Z_M, delta.z, lo, hi);
    // 0 <= fx x / z + cx + 0.5 <= WIDTH - 1, times z > 0; likewise for rows.
    float left = cx + 0.5, right = cx + 0.5 - float(WIDTH - 1u);
    float top = cy + 0.5, bottom = cy + 0.5 - float(HEIGHT - 1u);
    clip(fx * origin.x + left * origin.z, fx * delta.x + left * delta.z, lo, hi);
    clip(-(fx * origin.x + right * origin.z), -(fx * delta.x + right * delta.z), lo, hi);
    clip(fy * origin.y + top * origin.z, fy * delta.y + top * delta.z, lo, hi);
    clip(-(fy * origin.y + bottom * origin.z), -(fy * delta.y + bottom * delta.z), lo, hi);
  }
  if (!(lo <= hi)) {
    return;
  }
  int y_begin = max(int(floor(lo)) - 1, 0);
  int y_end = min(int(ceil(hi)) + 1, int(RESOLUTION) - 1);

  float inv_mu = 1.0 / pc.mu_m;
  // The y bricks of this column that get a voxel under BRICK_FREE_UNITS, one bit each (a brick's
  // first voxel also lies in the region of the brick before it), marked after the walk.
  // llvmpipe runs an if's body for every lane and pays for a loop on every pass, so the walk keeps
  // loops and atomics out of its per-voxel body.
  uvec4 low_bricks = uvec4(0u);
  uint index = x + (uint(y_begin) + z * RESOLUTION) * RESOLUTION;
  for (int y = y_begin; y <= y_end; ++y, index += RESOLUTION) {
    vec3 pos = origin + float(y) * delta;
    if (pos.z < NEAR_Z_M) {
      continue;
    }
    float inv_z = 1.0 / pos.z;
    vec2 pixel = vec2(fx * pos.x * inv_z + cx, fy * pos.y * inv_z + cy) + 0.5;
    if (pixel.x < 0.0 || pixel.x > float(WIDTH - 1u) || pixel.y < 0.0 ||
        pixel.y > float(HEIGHT - 1u)) {
      continue;
    }
    float depth = depth_m[uint(pixel.x) + uint(pixel.y) * WIDTH];
    if (depth == 0.0) {
      continue;
    }
    vec2 slope = pos.xy * inv_z;
    float diff = (depth - pos.z) * sqrt(1.0 + dot(slope, slope));
    if (diff > -pc.mu_m) {
      float sdf = min(1.0, diff * inv_mu);
      uint voxel = voxels[index];
      float tsdf = voxel_tsdf_units(voxel) * (1.0 / TSDF_SCALE);
      float weight = voxel_weight(voxel);
      tsdf = clamp((weight * tsdf + sdf) / (weight + 1.0), -1.0, 1.0);
      weight = min(weight + 1.0, pc.max_weight);
      // Truncated toward zero, as SLAMBench's float-to-short conversion.
      int units = int(tsdf * TSDF_SCALE);
      uint updated = (uint(units) & 0xFFFFu) | (uint(weight) << 16u);
      // Converged free space (tsdf 1 at the weight cap) comes back unchanged.
      if (updated != voxel) {
        voxels[index] = updated;
      }
      if (units < BRICK_FREE_UNITS) {
        uint by = uint(y) / BRICK;
        low_bricks[by >> 5u] |= 1u << (by & 31u);
        if (uint(y) % BRICK == 0u && y > 0) {
          by -= 1u;
          low_bricks[by >> 5u] |= 1u << (by & 31u);
        }
      }
    }
  }
  for (uint word = 0u; word < (RESOLUTION / BRICK + 31u) / 32u; ++word) {
    uint bits = low_bricks[word];
    while (bits != 0u) {
      mark_bricks(x, word * 32u + uint(findLSB(bits)), z);
      bits &= bits - 1u;
    }
  }
}
