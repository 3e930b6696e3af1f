#pragma once
// The CPU reference of every operator of network.hpp, in double precision: the oracle of the
// GPU runtime's tests and the "CPU" row of its comparisons. Weights are the network's float32
// values, widened; every sum is accumulated in double.
//
// Beside each value the reference can give a bound on how far a float32 evaluation of the same
// layer may lie from it when the layer's inputs are exactly the float32 values given (the
// per-layer error bound the tests use as their tolerance): for a sum of n products accumulated
// with one rounding per fused multiply-add, |fl(s) - s| <= gamma(n) * sum |terms| with
// gamma(n) = n u / (1 - n u), u = 2^-24 (Higham, Accuracy and Stability of Numerical
// Algorithms, eq. 3.5); activations carry it through their Lipschitz constant.
//
// Semantics the network description leaves to the runtime, and which the GPU shares:
//  - Resize Nearest rounds the mapped coordinate as TFLite and OpenCV do: Asymmetric takes
//    floor(x * in / out); HalfPixel floor((x + 0.5) * in / out); AlignCorners
//    floor(x * (in - 1) / (out - 1) + 0.5); each clamped to the input. All three are evaluated
//    in integers, so CPU and GPU pick the same pixel.
//  - Resize Bilinear clamps the mapped coordinate to [0, in - 1] (ONNX, TFLite, OpenCV).
//  - MaxUnpool writes each value at its index; where indices collide the last value in
//    row-major order wins. The GPU computes the same by gathering from the windows that contain
//    each output pixel, which is exact for indices produced by a MaxPool of the same geometry
//    (each index lies inside its own window); other indices are not supported.
#include <vector>

#include "pipelines/cnn/network.hpp"

namespace vkslam::cnn {

struct HostTensor {
  Shape shape;
  std::vector<double> data;  // NCHW, shape.elements() values
};

// Runs the whole network. `inputs` follow network.inputs; the result has one entry per tensor of
// the network (constants widened), indexed as network.tensors. Shapes must be inferred.
std::vector<HostTensor> run_reference(const Network& network,
                                      const std::vector<HostTensor>& inputs);

// Runs one layer on `tensors` (indexed as network.tensors; the layer's inputs must be filled)
// and writes its outputs there. Where `bounds` is given (same indexing), it also writes the
// float32 error bound of each output element, for float32-exact inputs.
void run_reference_layer(const Network& network, const Layer& layer,
                         std::vector<HostTensor>& tensors,
                         std::vector<HostTensor>* bounds = nullptr);

// gamma(n) = n u / (1 - n u), u = 2^-24.
double float_gamma(double n);

// The activation in double.
double activate(Activation activation, double x);

}  // namespace vkslam::cnn
