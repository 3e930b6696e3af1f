#version 450
// ORB's rotated BRIEF (OpenCV's computeOrbDescriptors, WTA_K = 2): per keypoint, each of the 256
// tests' two pattern points (x, y) is rotated by the keypoint's angle, x' = roundEven(x a - y b),
// y' = roundEven(x b + y a) in float with one rounding per operation (as OpenCV's scalar code),
// and bit t of the descriptor is I(p1) < I(p2) on the blurred level, least significant bit
// first: word t / 32, bit t % 32 (byte t / 8 of OpenCV's row, bit t % 8).
//
// The levels live in one buffer of uint8 pixels, 4 per uint32 little-endian, row-major with a
// stride; each level's interior pixel (0, 0) is at byte origin[level], rows stride[level] bytes
// apart. Samples are clamped to the bordered level (never reached for keypoints ORB keeps).
// One invocation per keypoint slot; slots >= count are left alone.
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint MAX_KEYPOINTS = 1;

struct Keypoint {
  int x;      // the centre on its level, interior pixel coordinates
  int y;
  uint level;
  float a;    // cos(angle)
  float b;    // sin(angle)
  uint reserved;
};

layout(std430, binding = 0) readonly buffer Levels { uint pixels[]; };
layout(std430, binding = 1) readonly buffer Keypoints {
  uint count;
  uint pad0, pad1, pad2;
  Keypoint keypoints[];
};
// 256 tests, one word each: int8 x1, y1, x2, y2 from the lowest byte.
layout(std430, binding = 2) readonly buffer Pattern { uint pattern[256]; };
layout(std430, binding = 3) writeonly buffer Descriptors { uint descriptors[]; };
layout(push_constant) uniform Push {
  uint origin[8];  // byte address of each level's interior (0, 0)
  uint stride[8];  // bytes per row
  // The bordered level's extent around its interior: x in [-border, width + border).
  uint width[8];
  uint height_border[8];  // height | border << 16
} push;

// The level's geometry, read from the push constants once per keypoint (the level differs from
// lane to lane, so each read is a gather).
struct Level {
  int origin;
  int stride;
  int width;
  int height;
  int border;
};

uint sample_at(Level l, int x, int y) {
  x = clamp(x, -l.border, l.width + l.border - 1);
  y = clamp(y, -l.border, l.height + l.border - 1);
  const uint address = uint(l.origin + y * l.stride + x);
  return bitfieldExtract(pixels[address >> 2], int((address & 3u) * 8u), 8);
}

int rotated(int u, int v, float c, float s, bool second) {
  // x' = u c - v s, y' = u s + v c, each product and the sum rounded to float (no fma).
  precise float p = float(u) * (second ? s : c);
  precise float q = float(v) * (second ? c : s);
  precise float r = second ? p + q : p - q;
  return int(roundEven(r));
}

void main() {
  const uint k = gl_GlobalInvocationID.x;
  if (k >= MAX_KEYPOINTS || k >= count) {
    return;
  }
  const Keypoint kp = keypoints[k];
  const uint level = min(kp.level, 7u);
  Level l;
  l.origin = int(push.origin[level]);
  l.stride = int(push.stride[level]);
  l.width = int(push.width[level]);
  l.height = int(push.height_border[level] & 0xffffu);
  l.border = int(push.height_border[level] >> 16);
  for (uint w = 0u; w < 8u; ++w) {
    uint bits = 0u;
    for (uint t = 0u; t < 32u; ++t) {
      const uint p = pattern[w * 32u + t];
      const int x1 = bitfieldExtract(int(p), 0, 8);
      const int y1 = bitfieldExtract(int(p), 8, 8);
      const int x2 = bitfieldExtract(int(p), 16, 8);
      const int y2 = bitfieldExtract(int(p), 24, 8);
      const uint i1 = sample_at(l, kp.x + rotated(x1, y1, kp.a, kp.b, false),
                                kp.y + rotated(x1, y1, kp.a, kp.b, true));
      const uint i2 = sample_at(l, kp.x + rotated(x2, y2, kp.a, kp.b, false),
                                kp.y + rotated(x2, y2, kp.a, kp.b, true));
      bits |= (i1 < i2 ? 1u : 0u) << t;
    }
    descriptors[k * 8u + w] = bits;
  }
}
