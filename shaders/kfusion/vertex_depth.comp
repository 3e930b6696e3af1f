#version 450
// vertex_depth: a raycast's vertex map (world coordinates) back to depth along the camera's z axis,
// so render_depth can colour it: depth_m = (camera_from_world * vertex).z, 0 where the raycast
// missed (vertex (0, 0, 0)). Not a SLAMBench kernel: its renders colour the input depth, the
// off-screen renderer (src/pipelines/kfusion/volume_renderer.hpp) colours the model's.
//
// OBSERVED_ONLY = 1 also gives 0 where a voxel of the hit's trilinear cell was never observed
// (weight 0). SLAMBench's raycast ignores weights, so a ray arriving from unobserved space (tsdf 1,
// the initial value) finds a false surface where that space meets the negative band behind an
// observed surface; a true surface's cell lies inside the observed band.
layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;
layout(constant_id = 0) const uint RESOLUTION = 256;
layout(constant_id = 1) const float SIZE_M = 4.8;
layout(constant_id = 2) const uint WIDTH = 320;
layout(constant_id = 3) const uint HEIGHT = 240;
layout(constant_id = 4) const uint OBSERVED_ONLY = 1;

layout(std430, binding = 0) readonly buffer VolumeBuffer { uint voxels[]; };
layout(std430, binding = 1) readonly buffer VertexBuffer { vec4 vertex[]; };
layout(std430, binding = 2) readonly buffer ViewBuffer {
  mat4 world_from_camera;
  mat4 camera_from_world;
} view;
layout(std430, binding = 3) writeonly buffer DepthBuffer { float depth_m[]; };

// Every voxel of the trilinear cell around `p` (voxel i's centre at (i + 0.5) * size / R, indices
// clamped to the volume as the interpolation clamps them) has weight > 0.
bool observed(vec3 p) {
  const int last = int(RESOLUTION) - 1;
  ivec3 base = ivec3(floor(p * (float(RESOLUTION) / SIZE_M) - 0.5));
  for (int dz = 0; dz < 2; ++dz) {
    for (int dy = 0; dy < 2; ++dy) {
      for (int dx = 0; dx < 2; ++dx) {
        ivec3 v = clamp(base + ivec3(dx, dy, dz), ivec3(0), ivec3(last));
        if ((voxels[uint(v.x) + (uint(v.y) + uint(v.z) * RESOLUTION) * RESOLUTION] >> 16u) == 0u) {
          return false;
        }
      }
    }
  }
  return true;
}

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= WIDTH * HEIGHT) {
    return;
  }
  vec3 v = vertex[i].xyz;
  if (v == vec3(0.0) || (OBSERVED_ONLY == 1u && !observed(v))) {
    depth_m[i] = 0.0;
    return;
  }
  // Only the third row of camera_from_world is needed.
  mat4 m = view.camera_from_world;
  depth_m[i] = m[0].z * v.x + m[1].z * v.y + m[2].z * v.z + m[3].z;
}
