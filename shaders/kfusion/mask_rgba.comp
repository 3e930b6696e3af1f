#version 450
// mask_rgba: black (alpha 255) wherever depth_m is 0, the image unchanged elsewhere. The off-screen
// renderer (src/pipelines/kfusion/volume_renderer.hpp) blanks its shaded and normal images where
// vertex_depth found no (observed) surface, so all its images show the same surface.
layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;
layout(constant_id = 0) const uint WIDTH = 320;
layout(constant_id = 1) const uint HEIGHT = 240;

layout(std430, binding = 0) readonly buffer DepthBuffer { float depth_m[]; };
layout(std430, binding = 1) buffer ImageBuffer { uint rgba[]; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= WIDTH * HEIGHT) {
    return;
  }
  if (!(depth_m[i] > 0.0)) {
    rgba[i] = 255u << 24u;
  }
}
