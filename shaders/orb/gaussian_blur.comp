#version 450
#extension GL_GOOGLE_include_directive : require
// OpenCV ORB's GaussianBlur(level, 7x7, sigma 2, BORDER_REFLECT_101) on one pyramid level held
// with its border in a level buffer (uint8 pixels, 4 per uint32, the lowest byte the leftmost):
// the interior (the level image) is blurred, reading the border pixels for the taps that leave
// it; the border (and the row padding up to the stride) is copied through unchanged. That is what
// ORB does: it blurs the level's ROI in place, and the ROI's neighbours are its reflect-101 border.
//
// Two arithmetics, bit for bit OpenCV's:
//   ARITHMETIC 0: the 8-bit fixed-point path cv::GaussianBlur takes for a whole CV_8U image
//     (ufixedpoint16 kernel K, sum 256): h = sum K[i] x[i] per row, out = (sum K[j] h[j] + 2^15)
//     >> 16.
//   ARITHMETIC 1: the float sepFilter2D path it takes for an ROI (ORB's case): h = x0 k0, then
//     h = fma(x[i], k[i], h), i = 1..6; out = roundEven(k3 h3 + sum fma over the symmetric pairs
//     (h[3-j] + h[3+j]) k[3+j]), saturated to 0..255. OpenCV's AVX2/AVX-512 code fuses those
//     multiply-adds, and Vulkan lets fma() be two roundings (lavapipe's is), so fma_exact forms
//     a * b + c in double: the product of two floats is exact there, and so is the sum for the
//     row pass (all terms are multiples of 2^-27 below 2^9) and for all but extreme column sums;
//     the one rounding is then the conversion to float, as a fused multiply-add's.
// One invocation per word of the bordered level and strip of rows, its line buffer in registers.

float fma_exact(float a, float b, float c) {
  precise double p = double(a) * double(b);
  precise double s = p + double(c);
  return float(s);
}

#include "orb_gaussian_blur.glsl"
