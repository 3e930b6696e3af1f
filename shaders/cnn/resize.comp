#version 450
// Bilinear or nearest resize, with source coordinates computed as exact rationals in integers
// (reference.hpp gives the rules): nearest picks the same pixel as the CPU; bilinear's weight
// is one rounding of an exact fraction.
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int C = 1;
layout(constant_id = 2) const int IH = 1;
layout(constant_id = 3) const int IW = 1;
layout(constant_id = 4) const int OH = 1;
layout(constant_id = 5) const int OW = 1;
layout(constant_id = 6) const bool BILINEAR = true;
layout(constant_id = 7) const int COORDINATES = 0;  // cnn::ResizeCoordinates

layout(std430, binding = 0) readonly buffer Input { float input_values[]; };
layout(std430, binding = 1) writeonly buffer Output { float output_values[]; };

int nearest_source(int x, int n_in, int n_out) {
  int s;
  if (COORDINATES == 2) {
    s = (x * n_in) / n_out;
  } else if (COORDINATES == 0) {
    s = ((2 * x + 1) * n_in) / (2 * n_out);
  } else {
    s = n_out > 1 ? (2 * x * (n_in - 1) + (n_out - 1)) / (2 * (n_out - 1)) : 0;
  }
  return clamp(s, 0, n_in - 1);
}

// (i0, i1) and the weight of i1.
void bilinear_source(int x, int n_in, int n_out, out int i0, out int i1, out float frac) {
  int num, den;
  if (COORDINATES == 2) {
    num = x * n_in;
    den = n_out;
  } else if (COORDINATES == 0) {
    num = (2 * x + 1) * n_in - n_out;
    den = 2 * n_out;
  } else {
    num = n_out > 1 ? x * (n_in - 1) : 0;
    den = n_out > 1 ? n_out - 1 : 1;
  }
  if (num <= 0) {
    i0 = 0;
    i1 = min(1, n_in - 1);
    frac = 0.0;
    return;
  }
  i0 = num / den;
  if (i0 >= n_in - 1) {
    i0 = n_in - 1;
    i1 = n_in - 1;
    frac = 0.0;
    return;
  }
  i1 = i0 + 1;
  frac = float(num - i0 * den) / float(den);
}

void main() {
  const int i = int(gl_GlobalInvocationID.x);
  if (i >= C * OH * OW) return;
  const int c = i / (OH * OW);
  const int oy = (i / OW) % OH;
  const int ox = i % OW;
  const int plane = c * IH * IW;
  if (!BILINEAR) {
    output_values[i] = input_values[plane + nearest_source(oy, IH, OH) * IW +
                                    nearest_source(ox, IW, OW)];
    return;
  }
  int y0, y1, x0, x1;
  float fy, fx;
  bilinear_source(oy, IH, OH, y0, y1, fy);
  bilinear_source(ox, IW, OW, x0, x1, fx);
  const float v00 = input_values[plane + y0 * IW + x0];
  const float v01 = input_values[plane + y0 * IW + x1];
  const float v10 = input_values[plane + y1 * IW + x0];
  const float v11 = input_values[plane + y1 * IW + x1];
  const float top = v00 + fx * (v01 - v00);
  const float bottom = v10 + fx * (v11 - v10);
  output_values[i] = top + fy * (bottom - top);
}
