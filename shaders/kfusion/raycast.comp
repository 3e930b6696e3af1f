#version 450
// raycast (SLAMBench's raycastKernel): for each pixel of the compute-size view, marches the TSDF
// from the near plane (or where the ray enters the volume) to the far plane and returns the
// surface point and normal in world coordinates. A miss gives vertex (0, 0, 0) and normal x =
// kInvalidNormal, as does a hit where the gradient vanishes (normal only).
//
// The seed's raycast IP works on a tile of 160x4 rays prefetched into BRAM. Here the workgroup is
// the tile (TILE_X x TILE_Y invocations, specialization constants), run by one CPU thread on
// lavapipe, whose cache plays the prefetch buffer; the default tile and why: volume.hpp (RayTile).
// Free space costs one read of the brick map per sample instead of eight voxels (volume.hpp); the
// march visits the same points either way.
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 4, local_size_y_id = 5, local_size_z = 1) in;
layout(constant_id = 0) const uint RESOLUTION = 256;
layout(constant_id = 1) const float SIZE_M = 4.8;
layout(constant_id = 2) const uint WIDTH = 320;
layout(constant_id = 3) const uint HEIGHT = 240;

layout(std430, binding = 0) readonly buffer VolumeBuffer { uint voxels[]; };
layout(std430, binding = 1) readonly buffer BrickBuffer { int brick_free[]; };
layout(std430, binding = 2) readonly buffer ViewBuffer {
  mat4 world_from_camera;
  mat4 camera_from_world;
} view;
layout(std430, binding = 3) writeonly buffer VertexBuffer { vec4 vertex[]; };
layout(std430, binding = 4) writeonly buffer NormalBuffer { vec4 normal[]; };

layout(push_constant) uniform Push {
  vec4 k;  // fx, fy, cx, cy
  float near_m;
  float far_m;
  float step_m;
  float largestep_m;
} pc;

#include "kfusion_volume.glsl"

void main() {
  uvec2 pixel = gl_GlobalInvocationID.xy;
  if (pixel.x >= WIDTH || pixel.y >= HEIGHT) {
    return;
  }
  uint i = pixel.x + pixel.y * WIDTH;
  mat4 m = view.world_from_camera;
  vec3 origin = m[3].xyz;
  vec3 ray = vec3((float(pixel.x) - pc.k.z) / pc.k.x, (float(pixel.y) - pc.k.w) / pc.k.y, 1.0);
  vec3 direction = mat3(m) * ray;
  float t = volume_raycast(origin, direction, pc.near_m, pc.far_m, pc.step_m, pc.largestep_m);
  if (t > 0.0) {
    vec3 hit = origin + direction * t;
    vertex[i] = vec4(hit, 0.0);
    vec3 g = volume_grad(hit);
    float length_g = length(g);
    normal[i] = length_g == 0.0 ? vec4(INVALID_NORMAL, 0.0, 0.0, 0.0) : vec4(g / length_g, 0.0);
  } else {
    vertex[i] = vec4(0.0);
    normal[i] = vec4(INVALID_NORMAL, 0.0, 0.0, 0.0);
  }
}
