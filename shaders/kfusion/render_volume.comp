#version 450
// render_volume (SLAMBench's renderVolumeKernel): raycasts the volume from a view (which may differ
// from the tracking pose) and shades the surface: Lambert from a point light plus ambient,
// clamp(max(n . normalize(light - p), 0) + ambient, 0, 1) * 255, truncated. Black where the ray
// misses or the gradient vanishes. SHADING = 1 draws the normal instead, n * 128 + 128 (SLAMBench's
// renderNormalKernel), for off-screen renders.
// Output: RGBA8 per pixel packed in a uint, R in the low byte, alpha 255.
#extension GL_GOOGLE_include_directive : require

layout(local_size_x_id = 4, local_size_y_id = 5, local_size_z = 1) in;
layout(constant_id = 0) const uint RESOLUTION = 256;
layout(constant_id = 1) const float SIZE_M = 4.8;
layout(constant_id = 2) const uint WIDTH = 320;
layout(constant_id = 3) const uint HEIGHT = 240;
layout(constant_id = 6) const uint SHADING = 0;  // 0 Lambert, 1 normals

layout(std430, binding = 0) readonly buffer VolumeBuffer { uint voxels[]; };
layout(std430, binding = 1) readonly buffer BrickBuffer { int brick_free[]; };
layout(std430, binding = 2) readonly buffer ViewBuffer {
  mat4 world_from_camera;
  mat4 camera_from_world;
} view;
layout(std430, binding = 3) writeonly buffer ImageBuffer { uint rgba[]; };

layout(push_constant) uniform Push {
  vec4 k;  // fx, fy, cx, cy
  float near_m;
  float far_m;
  float step_m;
  float largestep_m;
  vec4 light_m;  // xyz: the point light in world coordinates
  vec4 ambient;  // xyz
} pc;

#include "kfusion_volume.glsl"

uint pack_rgba(uvec3 c) { return c.r | (c.g << 8u) | (c.b << 16u) | (255u << 24u); }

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
  uvec3 colour = uvec3(0u);
  if (t > 0.0) {
    vec3 hit = origin + direction * t;
    vec3 g = volume_grad(hit);
    float length_g = length(g);
    if (length_g > 0.0) {
      vec3 n = g / length_g;
      if (SHADING == 1u) {
        colour = uvec3(clamp(n * 128.0 + 128.0, 0.0, 255.0));
      } else {
        float lambert = max(dot(n, normalize(pc.light_m.xyz - hit)), 0.0);
        colour = uvec3(clamp(vec3(lambert) + pc.ambient.xyz, 0.0, 1.0) * 255.0);
      }
    }
  }
  rgba[i] = pack_rgba(colour);
}
