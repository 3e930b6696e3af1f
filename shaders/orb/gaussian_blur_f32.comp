#version 450
// gaussian_blur.comp for devices without shaderFloat64: the same blur with fma_exact as a*b + c
// in float, two roundings, so ARITHMETIC 1 (OpenCV's float path) may differ from OpenCV by one
// level in about 1e-5 of pixels; ARITHMETIC 0 (fixed point) is exact.
#extension GL_GOOGLE_include_directive : require

float fma_exact(float a, float b, float c) {
  precise float p = a * b;
  precise float s = p + c;
  return s;
}

#include "orb_gaussian_blur.glsl"
