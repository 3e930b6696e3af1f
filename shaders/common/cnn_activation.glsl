// The activations of the CNN runtime, by cnn::Activation's value (None, Relu, Relu6, HardSwish,
// Sigmoid); `mode` is a specialization constant, so the branches fold away.
float cnn_activate(int mode, float x) {
  if (mode == 1) return max(x, 0.0);
  if (mode == 2) return clamp(x, 0.0, 6.0);
  if (mode == 3) return x * clamp(x + 3.0, 0.0, 6.0) / 6.0;
  if (mode == 4) return 1.0 / (1.0 + exp(-x));
  return x;
}
