#version 450
#extension GL_EXT_control_flow_attributes : require
// One level of a Lucas-Kanade pyramid from the one below it, as cv::pyrDown defines it: the
// 5 x 5 Gaussian [1 4 6 4 1] (x) [1 4 6 4 1] / 256 at (2x, 2y) of the source, BORDER_REFLECT_101,
// into a level of ((w + 1) / 2) x ((h + 1) / 2). Kept in float (no rounding to bytes). Both
// levels lie in one pyramid buffer (level l at the sum of the sizes of the levels below). One
// invocation per destination pixel.
layout(local_size_x_id = 0, local_size_y_id = 1) in;

layout(std430, binding = 0) buffer Pyramid { float pyramid[]; };

layout(push_constant) uniform Push {
  uint src_width;
  uint src_height;
  uint src_offset;  // floats
  uint dst_width;
  uint dst_height;
  uint dst_offset;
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
  const uvec2 p = gl_GlobalInvocationID.xy;
  if (p.x >= pc.dst_width || p.y >= pc.dst_height) {
    return;
  }
  const float taps[5] = float[5](1.0, 4.0, 6.0, 4.0, 1.0);
  int xs[5];
  [[unroll]] for (int i = 0; i < 5; ++i) {
    xs[i] = reflect101(2 * int(p.x) + i - 2, int(pc.src_width));
  }
  float sum = 0.0;
  [[unroll]] for (int j = 0; j < 5; ++j) {
    const uint row = pc.src_offset +
                     uint(reflect101(2 * int(p.y) + j - 2, int(pc.src_height))) * pc.src_width;
    float line = 0.0;
    [[unroll]] for (int i = 0; i < 5; ++i) {
      line += taps[i] * pyramid[row + uint(xs[i])];
    }
    sum += taps[j] * line;
  }
  pyramid[pc.dst_offset + p.y * pc.dst_width + p.x] = sum * (1.0 / 256.0);
}
