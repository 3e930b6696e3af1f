#version 450
// Eq. (5) and (6): maskg = maskf > BETA (the expanded target), inverted so that the target is 0
// and the background 1, and the Hadamard product with the depth map: a filtered pixel's depth is
// 0 (no data). Also writes the expanded mask (255 = removed) for the overlays. One invocation per
// pixel.
layout(local_size_x_id = 0, local_size_y_id = 1) in;
layout(constant_id = 2) const uint WIDTH = 640;
layout(constant_id = 3) const uint HEIGHT = 480;
layout(constant_id = 4) const float BETA = 0.1;

layout(std430, binding = 0) readonly buffer MeanBuffer { float mask_f[]; };
layout(std430, binding = 1) readonly buffer DepthBuffer { float depth_m[]; };
layout(std430, binding = 2) writeonly buffer FilteredBuffer { float depth_filtered_m[]; };
layout(std430, binding = 3) writeonly buffer ExpandedBuffer { uint expanded_mask[]; };

void main() {
  uvec2 p = gl_GlobalInvocationID.xy;
  if (p.x >= WIDTH || p.y >= HEIGHT) {
    return;
  }
  uint i = p.y * WIDTH + p.x;
  float keep = mask_f[i] > BETA ? 0.0 : 1.0;
  depth_filtered_m[i] = depth_m[i] * keep;
  expanded_mask[i] = keep == 0.0 ? 255u : 0u;
}
