#version 450
// One level of the previous frame's pyramid -> its gradients: the Scharr operator
// [3 10 3]^T (x) [-1 0 1] / 32 and its transpose, BORDER_REFLECT_101, in grey levels per pixel
// (cv::Scharr / 32, which Lucas-Kanade's normal equations take). Level l's gradients lie at the
// same offset in the gradient buffer (two floats a pixel) as its values in the pyramid. One
// invocation per pixel.
layout(local_size_x_id = 0, local_size_y_id = 1) in;

layout(std430, binding = 0) readonly buffer Pyramid { float pyramid[]; };
layout(std430, binding = 1) writeonly buffer Gradients { vec2 gradients[]; };

layout(push_constant) uniform Push {
  uint width;
  uint height;
  uint offset;  // pixels
} pc;

int reflect101(int p, int len) {
  if (len == 1) {
    return 0;
  }
  while (p < 0 || p >= len) {
    p = p < 0 ? -p : 2 * len - 2 - p;
  }
  return p;
}

void main() {
  const uint w = pc.width, h = pc.height, offset = pc.offset;
  const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (p.x >= int(w) || p.y >= int(h)) {
    return;
  }
  const int x0 = reflect101(p.x - 1, int(w)), x2 = reflect101(p.x + 1, int(w));
  const uint r0 = offset + uint(reflect101(p.y - 1, int(h))) * w;
  const uint r1 = offset + uint(p.y) * w;
  const uint r2 = offset + uint(reflect101(p.y + 1, int(h))) * w;
  const float a = pyramid[r0 + uint(x0)], b = pyramid[r0 + uint(p.x)], c = pyramid[r0 + uint(x2)];
  const float d = pyramid[r1 + uint(x0)], f = pyramid[r1 + uint(x2)];
  const float g = pyramid[r2 + uint(x0)], k = pyramid[r2 + uint(p.x)], m = pyramid[r2 + uint(x2)];
  const float gx = 3.0 * (c - a) + 10.0 * (f - d) + 3.0 * (m - g);
  const float gy = 3.0 * (g - a) + 10.0 * (k - b) + 3.0 * (m - c);
  gradients[r1 + uint(p.x)] = vec2(gx, gy) * (1.0 / 32.0);
}
