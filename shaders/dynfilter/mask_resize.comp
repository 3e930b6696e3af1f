#version 450
// The target mask maskI at the depth map's size: the network's person probability (or a 0/1 mask)
// at its own size, resampled bilinearly with half-pixel centres and the edge pixels clamped, then
// 1 where it exceeds the person threshold and 0 elsewhere. One invocation per output pixel.
layout(local_size_x_id = 0, local_size_y_id = 1) in;
layout(constant_id = 2) const uint IN_WIDTH = 256;
layout(constant_id = 3) const uint IN_HEIGHT = 256;
layout(constant_id = 4) const uint OUT_WIDTH = 640;
layout(constant_id = 5) const uint OUT_HEIGHT = 480;
layout(constant_id = 6) const float PERSON_THRESHOLD = 0.5;

layout(std430, binding = 0) readonly buffer PersonBuffer { float person[]; };
layout(std430, binding = 1) writeonly buffer MaskBuffer { float mask_i[]; };

float at(int x, int y) {
  return person[uint(clamp(y, 0, int(IN_HEIGHT) - 1)) * IN_WIDTH +
                uint(clamp(x, 0, int(IN_WIDTH) - 1))];
}

void main() {
  uvec2 p = gl_GlobalInvocationID.xy;
  if (p.x >= OUT_WIDTH || p.y >= OUT_HEIGHT) {
    return;
  }
  vec2 scale = vec2(float(IN_WIDTH) / float(OUT_WIDTH), float(IN_HEIGHT) / float(OUT_HEIGHT));
  vec2 src = max((vec2(p) + 0.5) * scale - 0.5, vec2(0.0));
  ivec2 q = ivec2(floor(src));
  vec2 f = src - vec2(q);
  float top = mix(at(q.x, q.y), at(q.x + 1, q.y), f.x);
  float bottom = mix(at(q.x, q.y + 1), at(q.x + 1, q.y + 1), f.x);
  float value = mix(top, bottom, f.y);
  mask_i[p.y * OUT_WIDTH + p.x] = value > PERSON_THRESHOLD ? 1.0 : 0.0;
}
