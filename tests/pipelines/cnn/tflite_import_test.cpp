// The TFLite importer: small models built here with the FlatBuffers object API, run through the
// CPU reference after import and compared with the TFLite definitions of the operators written
// out directly in NHWC (so a wrong weight transpose, padding or flatten order fails); its one-line
// errors; and MediaPipe's selfie segmentation models (fetched by scripts/fetch-models): their
// imported structure, and the GPU runtime against the CPU reference on photographs of people.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "import_fixtures.hpp"
#include "pipelines/cnn/import_support.hpp"
#include "pipelines/cnn/reference.hpp"
#include "pipelines/cnn/runtime.hpp"
#include "pipelines/cnn/tflite/schema_generated.h"
#include "pipelines/cnn/tflite_import.hpp"
#include "support/vulkan.hpp"
#include "util/error.hpp"

namespace vkslam::cnn {
namespace {

namespace tfl = vkslam::tflite;
using test::count_layers;

// float16 bits of a value float16 holds exactly (normal or zero).
std::uint16_t exact_half(float v) {
  if (v == 0.0f)
    return 0;
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(v);
  const std::uint32_t sign = bits >> 31, exponent = (bits >> 23) & 0xffu,
                      mantissa = bits & 0x7fffffu;
  EXPECT_EQ(mantissa & 0x1fffu, 0u) << v << " is not a float16";
  return static_cast<std::uint16_t>((sign << 15) | ((exponent - 112u) << 10) | (mantissa >> 13));
}

class TfliteModel {
 public:
  TfliteModel() {
    model_.version = 3;
    model_.buffers.push_back(std::make_unique<tfl::BufferT>());  // buffer 0: no data
    model_.subgraphs.push_back(std::make_unique<tfl::SubGraphT>());
  }
  tfl::SubGraphT& graph() { return *model_.subgraphs[0]; }

  int tensor(const std::string& name, std::vector<int> shape,
             tfl::TensorType type = tfl::TensorType::FLOAT32, std::vector<std::uint8_t> data = {}) {
    auto t = std::make_unique<tfl::TensorT>();
    t->name = name;
    t->shape = std::move(shape);
    t->type = type;
    if (!data.empty()) {
      auto b = std::make_unique<tfl::BufferT>();
      b->data = std::move(data);
      t->buffer = static_cast<std::uint32_t>(model_.buffers.size());
      model_.buffers.push_back(std::move(b));
    }
    graph().tensors.push_back(std::move(t));
    return static_cast<int>(graph().tensors.size()) - 1;
  }
  template <typename T>
  static std::vector<std::uint8_t> bytes(const std::vector<T>& values) {
    std::vector<std::uint8_t> b(values.size() * sizeof(T));
    std::memcpy(b.data(), values.data(), b.size());
    return b;
  }
  int floats(const std::string& name, std::vector<int> shape, const std::vector<float>& v) {
    return tensor(name, std::move(shape), tfl::TensorType::FLOAT32, bytes(v));
  }
  int ints(const std::string& name, std::vector<int> shape, const std::vector<std::int32_t>& v) {
    return tensor(name, std::move(shape), tfl::TensorType::INT32, bytes(v));
  }
  // float16 weights behind a DEQUANTIZE, as MediaPipe stores them.
  int halves(const std::string& name, std::vector<int> shape, const std::vector<float>& v) {
    std::vector<std::uint16_t> h;
    for (float x : v)
      h.push_back(exact_half(x));
    const int packed = tensor(name + "/fp16", shape, tfl::TensorType::FLOAT16, bytes(h));
    const int out = tensor(name, shape);
    op(tfl::BuiltinOperator::DEQUANTIZE, {packed}, {out});
    return out;
  }

  template <typename Options = std::nullptr_t>
  void op(tfl::BuiltinOperator code, std::vector<int> inputs, std::vector<int> outputs,
          Options options = nullptr, const std::string& custom = "",
          std::vector<std::uint8_t> custom_options = {}) {
    auto o = std::make_unique<tfl::OperatorT>();
    o->opcode_index = opcode(code, custom);
    o->inputs = std::move(inputs);
    o->outputs = std::move(outputs);
    if constexpr (!std::is_same_v<Options, std::nullptr_t>)
      o->builtin_options.Set(std::move(options));
    o->custom_options = std::move(custom_options);
    graph().operators.push_back(std::move(o));
  }
  void io(std::vector<int> inputs, std::vector<int> outputs) {
    graph().inputs = std::move(inputs);
    graph().outputs = std::move(outputs);
  }
  std::vector<std::uint8_t> finish() {
    flatbuffers::FlatBufferBuilder fbb;
    fbb.Finish(tfl::Model::Pack(fbb, &model_), tfl::ModelIdentifier());
    return {fbb.GetBufferPointer(), fbb.GetBufferPointer() + fbb.GetSize()};
  }

 private:
  std::uint32_t opcode(tfl::BuiltinOperator code, const std::string& custom) {
    for (std::size_t i = 0; i < model_.operator_codes.size(); ++i)
      if (model_.operator_codes[i]->builtin_code == code &&
          model_.operator_codes[i]->custom_code == custom)
        return static_cast<std::uint32_t>(i);
    auto c = std::make_unique<tfl::OperatorCodeT>();
    c->builtin_code = code;
    c->deprecated_builtin_code = static_cast<std::int8_t>(std::min(static_cast<int>(code), 127));
    c->custom_code = custom;
    model_.operator_codes.push_back(std::move(c));
    return static_cast<std::uint32_t>(model_.operator_codes.size()) - 1;
  }
  tfl::ModelT model_;
};

// An NHWC image in double.
struct Nhwc {
  int h = 0, w = 0, c = 0;
  std::vector<double> v;
  double& at(int y, int x, int ch) { return v[(std::size_t(y) * w + x) * c + ch]; }
  double at(int y, int x, int ch) const { return v[(std::size_t(y) * w + x) * c + ch]; }
};

Nhwc nhwc(int h, int w, int c) {
  return {h, w, c, std::vector<double>(std::size_t(h) * w * c, 0.0)};
}

std::vector<float> random_float16s(std::size_t n, std::mt19937& rng) {
  std::uniform_int_distribution<int> k(-256, 256);
  std::vector<float> v(n);
  for (float& x : v)
    x = static_cast<float>(k(rng)) / 256.0f;
  return v;
}

// TensorFlow's SAME padding before the window (the odd pixel goes after).
int same_pad_before(int in, int k, int s, int d) {
  const int out = (in + s - 1) / s;
  return std::max((out - 1) * s + (k - 1) * d + 1 - in, 0) / 2;
}

// CONV_2D: weight OHWI, SAME or explicit zero padding.
Nhwc conv_nhwc(const Nhwc& x, const std::vector<float>& w, const std::vector<float>& b, int co,
               int k, int s, int pad_top, int pad_left, int out_h, int out_w) {
  Nhwc y = nhwc(out_h, out_w, co);
  for (int oy = 0; oy < out_h; ++oy)
    for (int ox = 0; ox < out_w; ++ox)
      for (int o = 0; o < co; ++o) {
        double sum = b.empty() ? 0.0 : b[o];
        for (int ky = 0; ky < k; ++ky)
          for (int kx = 0; kx < k; ++kx) {
            const int iy = oy * s - pad_top + ky, ix = ox * s - pad_left + kx;
            if (iy < 0 || ix < 0 || iy >= x.h || ix >= x.w)
              continue;
            for (int i = 0; i < x.c; ++i)
              sum += double(w[((std::size_t(o) * k + ky) * k + kx) * x.c + i]) * x.at(iy, ix, i);
          }
        y.at(oy, ox, o) = sum;
      }
  return y;
}

std::vector<HostTensor> nchw_input(const Nhwc& x) {
  HostTensor t{Shape{1, x.c, x.h, x.w}, std::vector<double>(x.v.size())};
  for (int c = 0; c < x.c; ++c)
    for (int y = 0; y < x.h; ++y)
      for (int xx = 0; xx < x.w; ++xx)
        t.data[(std::size_t(c) * x.h + y) * x.w + xx] = x.at(y, xx, c);
  return {t};
}

void expect_same_image(const HostTensor& got, const Nhwc& want) {
  ASSERT_EQ(got.shape, (Shape{1, want.c, want.h, want.w}));
  for (int c = 0; c < want.c; ++c)
    for (int y = 0; y < want.h; ++y)
      for (int x = 0; x < want.w; ++x)
        ASSERT_NEAR(got.data[(std::size_t(c) * want.h + y) * want.w + x], want.at(y, x, c), 1e-9)
            << "c " << c << " y " << y << " x " << x;
}

TEST(TfliteImport, ConvolutionsPaddingAndFloat16WeightsMatchTheNhwcDefinitions) {
  std::mt19937 rng(21);
  TfliteModel m;
  // CONV_2D 3x3 stride 2 SAME on 7x9x3, float16 weights; DEPTHWISE_CONV_2D multiplier 2 SAME;
  // PAD (1, 1, 0, 2) then CONV_2D VALID; TRANSPOSE_CONV stride 2 SAME to 8x10.
  const std::vector<float> w1 = random_float16s(4 * 3 * 3 * 3, rng), b1 = random_float16s(4, rng);
  const std::vector<float> w2 = random_float16s(1 * 3 * 3 * 8, rng), b2 = random_float16s(8, rng);
  const std::vector<float> w3 = random_float16s(2 * 3 * 3 * 8, rng), b3 = random_float16s(2, rng);
  const std::vector<float> w4 = random_float16s(3 * 3 * 3 * 2, rng);
  const int x = m.tensor("x", {1, 7, 9, 3});
  const int t1 = m.tensor("t1", {1, 4, 5, 4}), t2 = m.tensor("t2", {1, 4, 5, 8});
  const int t2p = m.tensor("t2_padded", {1, 6, 7, 8}), t3 = m.tensor("t3", {1, 4, 5, 2});
  const int t4 = m.tensor("t4", {1, 8, 10, 3});
  tfl::Conv2DOptionsT c1;
  c1.padding = tfl::Padding::SAME;
  c1.stride_h = c1.stride_w = 2;
  m.op(tfl::BuiltinOperator::CONV_2D,
       {x, m.halves("w1", {4, 3, 3, 3}, w1), m.floats("b1", {4}, b1)}, {t1}, c1);
  tfl::DepthwiseConv2DOptionsT d2;
  d2.padding = tfl::Padding::SAME;
  d2.stride_h = d2.stride_w = 1;
  d2.depth_multiplier = 2;
  m.op(tfl::BuiltinOperator::DEPTHWISE_CONV_2D,
       {t1, m.halves("w2", {1, 3, 3, 8}, w2), m.floats("b2", {8}, b2)}, {t2}, d2);
  m.op(tfl::BuiltinOperator::PAD, {t2, m.ints("paddings", {4, 2}, {0, 0, 1, 1, 0, 2, 0, 0})}, {t2p},
       tfl::PadOptionsT{});
  tfl::Conv2DOptionsT c3;
  c3.padding = tfl::Padding::VALID;
  c3.stride_h = c3.stride_w = 1;
  m.op(tfl::BuiltinOperator::CONV_2D,
       {t2p, m.floats("w3", {2, 3, 3, 8}, w3), m.floats("b3", {2}, b3)}, {t3}, c3);
  tfl::TransposeConvOptionsT tc;
  tc.padding = tfl::Padding::SAME;
  tc.stride_h = tc.stride_w = 2;
  m.op(tfl::BuiltinOperator::TRANSPOSE_CONV,
       {m.ints("out_shape", {4}, {1, 8, 10, 3}), m.floats("w4", {3, 3, 3, 2}, w4), t3}, {t4}, tc);
  m.io({x}, {t4});
  const std::vector<std::uint8_t> bytes = m.finish();
  const Network net = import_tflite_bytes(bytes, "convs.tflite");
  EXPECT_EQ(count_layers(net, OpType::Conv), 3);
  EXPECT_EQ(count_layers(net, OpType::ConvTranspose), 1);
  EXPECT_EQ(net.layers.size(), 4u);  // DEQUANTIZE and PAD leave no layer

  Nhwc in = nhwc(7, 9, 3);
  std::uniform_real_distribution<double> value(-1, 1);
  for (double& v : in.v)
    v = static_cast<float>(value(rng));
  const Nhwc y1 = conv_nhwc(in, w1, b1, 4, 3, 2, same_pad_before(7, 3, 2, 1),
                            same_pad_before(9, 3, 2, 1), 4, 5);
  Nhwc y2 = nhwc(4, 5, 8);
  for (int oy = 0; oy < 4; ++oy)
    for (int ox = 0; ox < 5; ++ox)
      for (int o = 0; o < 8; ++o) {  // output channel o reads input channel o / multiplier
        double sum = b2[o];
        for (int ky = 0; ky < 3; ++ky)
          for (int kx = 0; kx < 3; ++kx) {
            const int iy = oy - 1 + ky, ix = ox - 1 + kx;
            if (iy >= 0 && ix >= 0 && iy < 4 && ix < 5)
              sum += double(w2[(ky * 3 + kx) * 8 + o]) * y1.at(iy, ix, o / 2);
          }
        y2.at(oy, ox, o) = sum;
      }
  const Nhwc y3 =
      conv_nhwc(y2, w3, b3, 2, 3, 1, 1, 0, 4, 5);  // the PAD: 1 on top, none on the left
  // TRANSPOSE_CONV: each input pixel scatters through the OHWI filter to i * stride - pad + k.
  Nhwc y4 = nhwc(8, 10, 3);
  const int pad_y = same_pad_before(8, 3, 2, 1), pad_x = same_pad_before(10, 3, 2, 1);
  for (int iy = 0; iy < 4; ++iy)
    for (int ix = 0; ix < 5; ++ix)
      for (int ky = 0; ky < 3; ++ky)
        for (int kx = 0; kx < 3; ++kx) {
          const int oy = iy * 2 - pad_y + ky, ox = ix * 2 - pad_x + kx;
          if (oy < 0 || ox < 0 || oy >= 8 || ox >= 10)
            continue;
          for (int o = 0; o < 3; ++o)
            for (int i = 0; i < 2; ++i)
              y4.at(oy, ox, o) += double(w4[((o * 3 + ky) * 3 + kx) * 2 + i]) * y3.at(iy, ix, i);
        }
  const std::vector<HostTensor> got = run_reference(net, nchw_input(in));
  expect_same_image(got[net.outputs[0]], y4);
}

TEST(TfliteImport, FullyConnectedAfterReshapeReadsTheNhwcFlattenOrder) {
  std::mt19937 rng(22);
  TfliteModel m;
  const std::vector<float> w = random_float16s(5 * 24, rng), b = random_float16s(5, rng);
  const std::vector<float> shift = random_float16s(4, rng);
  const int x = m.tensor("x", {1, 2, 3, 4}), flat = m.tensor("flat", {1, 24}),
            y = m.tensor("y", {1, 5});
  const int mean = m.tensor("mean", {1, 1, 1, 4}), shifted = m.tensor("shifted", {1, 1, 1, 4});
  m.op(tfl::BuiltinOperator::RESHAPE, {x, m.ints("shape", {2}, {1, 24})}, {flat});
  m.op(tfl::BuiltinOperator::FULLY_CONNECTED,
       {flat, m.floats("w", {5, 24}, w), m.floats("b", {5}, b)}, {y},
       tfl::FullyConnectedOptionsT{});
  tfl::ReducerOptionsT keep;
  keep.keep_dims = true;
  m.op(tfl::BuiltinOperator::MEAN, {x, m.ints("axes", {2}, {1, 2})}, {mean}, keep);
  tfl::AddOptionsT relu6;
  relu6.fused_activation_function = tfl::ActivationFunctionType::RELU6;
  m.op(tfl::BuiltinOperator::ADD, {m.floats("shift", {4}, shift), mean}, {shifted}, relu6);
  m.io({x}, {y, shifted});
  const std::vector<std::uint8_t> bytes = m.finish();
  const Network net = import_tflite_bytes(bytes, "fc.tflite");
  EXPECT_EQ(count_layers(net, OpType::FullyConnected), 1);
  EXPECT_EQ(count_layers(net, OpType::GlobalAveragePool), 1);

  Nhwc in = nhwc(2, 3, 4);
  std::uniform_real_distribution<double> value(-1, 1);
  for (double& v : in.v)
    v = static_cast<float>(value(rng));
  const std::vector<HostTensor> got = run_reference(net, nchw_input(in));
  const HostTensor& fc = got[net.outputs[0]];
  ASSERT_EQ(fc.data.size(), 5u);
  for (int o = 0; o < 5; ++o) {
    double sum = b[o];
    for (int i = 0; i < 24; ++i)
      sum += double(w[o * 24 + i]) * in.v[i];  // TFLite reads NHWC memory order
    EXPECT_NEAR(fc.data[o], sum, 1e-9) << o;
  }
  const HostTensor& sh = got[net.outputs[1]];
  for (int c = 0; c < 4; ++c) {
    double sum = 0;
    for (int p = 0; p < 6; ++p)
      sum += in.v[p * 4 + c];
    EXPECT_NEAR(sh.data[c], std::clamp(sum / 6 + shift[c], 0.0, 6.0), 1e-9) << c;
  }
}

TEST(TfliteImport, PoolsResizeAndConcatenationMapTheirOptions) {
  TfliteModel m;
  const int x = m.tensor("x", {1, 6, 8, 2});
  const int mp = m.tensor("max", {1, 3, 4, 2}), ap = m.tensor("avg", {1, 3, 4, 2}),
            cat = m.tensor("cat", {1, 3, 4, 4});
  const int bl = m.tensor("bilinear", {1, 6, 8, 4}), nn = m.tensor("nearest", {1, 6, 8, 4}),
            y = m.tensor("y", {1, 6, 8, 4});
  tfl::Pool2DOptionsT pool;
  pool.padding = tfl::Padding::SAME;
  pool.stride_h = pool.stride_w = 2;
  pool.filter_height = pool.filter_width = 3;
  m.op(tfl::BuiltinOperator::MAX_POOL_2D, {x}, {mp}, pool);
  pool.fused_activation_function = tfl::ActivationFunctionType::RELU;
  m.op(tfl::BuiltinOperator::AVERAGE_POOL_2D, {x}, {ap}, pool);
  tfl::ConcatenationOptionsT axis;
  axis.axis = 3;
  m.op(tfl::BuiltinOperator::CONCATENATION, {mp, ap}, {cat}, axis);
  tfl::ResizeBilinearOptionsT half;
  half.half_pixel_centers = true;
  m.op(tfl::BuiltinOperator::RESIZE_BILINEAR, {cat, m.ints("size", {2}, {6, 8})}, {bl}, half);
  m.op(tfl::BuiltinOperator::RESIZE_NEAREST_NEIGHBOR, {cat, m.ints("size2", {2}, {6, 8})}, {nn},
       tfl::ResizeNearestNeighborOptionsT{});
  m.op(tfl::BuiltinOperator::MUL, {bl, nn}, {y}, tfl::MulOptionsT{});
  m.io({x}, {y});
  const std::vector<std::uint8_t> bytes = m.finish();
  const Network net = import_tflite_bytes(bytes, "pools.tflite");
  ASSERT_EQ(net.layers.size(), 7u);  // the average pool's ReLU runs as a layer of its own
  const Layer& max = net.layers[0];
  EXPECT_EQ(max.type, OpType::MaxPool);
  EXPECT_EQ(max.pad_top, 0);  // SAME on 6 with 3 / 2: one pixel, after
  EXPECT_EQ(max.pad_bottom, 1);
  EXPECT_EQ(max.pad_right, 1);
  EXPECT_EQ(net.layers[1].type, OpType::AveragePool);
  EXPECT_FALSE(net.layers[1].count_include_pad);
  EXPECT_EQ(net.layers[2].type, OpType::Activation);
  EXPECT_EQ(net.layers[2].activation, Activation::Relu);
  EXPECT_EQ(net.layers[3].type, OpType::Concat);
  EXPECT_EQ(net.layers[4].resize_mode, ResizeMode::Bilinear);
  EXPECT_EQ(net.layers[4].resize_coordinates, ResizeCoordinates::HalfPixel);
  EXPECT_EQ(net.layers[5].resize_mode, ResizeMode::Nearest);
  EXPECT_EQ(net.layers[5].resize_coordinates, ResizeCoordinates::Asymmetric);
  EXPECT_EQ(net.tensors[net.outputs[0]].shape, (Shape{1, 4, 6, 8}));
}

TEST(TfliteImport, UnsupportedOperatorNamesTheFileItsIndexAndName) {
  TfliteModel m;
  const int x = m.tensor("x", {1, 2, 2, 3}), r = m.tensor("r", {1, 2, 2, 3}),
            y = m.tensor("y", {1, 2, 2, 3});
  m.op(tfl::BuiltinOperator::RELU, {x}, {r});
  m.op(tfl::BuiltinOperator::SOFTMAX, {r}, {y});
  m.io({x}, {y});
  const std::vector<std::uint8_t> bytes = m.finish();
  try {
    import_tflite_bytes(bytes, "model.tflite");
    FAIL() << "imported a SOFTMAX";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "model.tflite: operator 1 'SOFTMAX' is not supported");
  }
}

TEST(TfliteImport, CorruptOrTruncatedFilesGiveOneLine) {
  TfliteModel m;
  const int x = m.tensor("x", {1, 2, 2, 3}), y = m.tensor("y", {1, 2, 2, 3});
  m.op(tfl::BuiltinOperator::RELU, {x}, {y});
  m.io({x}, {y});
  const std::vector<std::uint8_t> good = m.finish();
  EXPECT_NO_THROW(import_tflite_bytes(good, "ok.tflite"));
  std::vector<std::vector<std::uint8_t>> bad = {{}, std::vector<std::uint8_t>(64, 0xff)};
  for (std::size_t cut : {good.size() / 4, good.size() / 2, good.size() - 8})
    bad.emplace_back(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(cut));
  std::vector<std::uint8_t> scrambled = good;
  for (std::size_t i = 8; i < scrambled.size(); i += 5)
    scrambled[i] ^= 0x5a;
  bad.push_back(scrambled);
  for (const auto& b : bad) {
    try {
      import_tflite_bytes(b, "bad.tflite");
      ADD_FAILURE() << "imported " << b.size() << " corrupt bytes";
    } catch (const Error& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.rfind("bad.tflite: ", 0), 0u) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
  }
}

// Found by fuzz/tflite_fuzz.cpp: a constant whose shape multiplies out to more elements than any
// FlatBuffer holds was allocated before its data size was checked (a timeout, or bad_alloc), and
// a negative dimension made the count negative.
TEST(TfliteImport, ConstantShapesThatNoDataCanFillGiveOneLine) {
  for (const std::vector<int>& shape : std::vector<std::vector<int>>{
           {65536, 65536, 65536, 3}, {2147483647, 2147483647}, {-1, 4}, {4, -2147483647}}) {
    TfliteModel m;
    const int x = m.tensor("x", {1, 2, 2, 4}), y = m.tensor("y", {1, 2, 2, 4});
    m.floats("huge", shape, {1.0f, 2.0f, 3.0f, 4.0f});
    m.op(tfl::BuiltinOperator::RELU, {x}, {y});
    m.io({x}, {y});
    try {
      import_tflite_bytes(m.finish(), "huge.tflite");
      ADD_FAILURE() << "imported a constant of shape " << shape[0] << "x" << shape[1];
    } catch (const Error& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.rfind("huge.tflite: tensor 'huge' has ", 0), 0u) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
  }
}

TEST(ModelImport, PicksTheImporterByExtension) {
  try {
    import_model("weights.pb");
    FAIL() << "imported a .pb";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "weights.pb: unknown model format '.pb' (expected .onnx or .tflite)");
  }
  EXPECT_THROW(import_model("/nonexistent/model.tflite"), Error);
  EXPECT_THROW(import_model("/nonexistent/model.onnx"), Error);
}

// MediaPipe's selfie segmentation, as scripts/fetch-models caches it.
class MediaPipeSelfie : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    path_ = test::mediapipe_model(GetParam());
    if (!std::filesystem::exists(path_))
      GTEST_SKIP() << path_ << " is absent: run scripts/fetch-models (needs npm and the network)";
  }
  std::filesystem::path path_;
};

TEST_P(MediaPipeSelfie, ImportsToItsKnownStructure) {
  const Network net = import_tflite(path_);
  const bool landscape = std::string(GetParam()).find("landscape") != std::string::npos;
  const int h = landscape ? 144 : 256;
  // The file holds 43 CONV_2D and 11 DEPTHWISE_CONV_2D, one Convolution2DTransposeBias, 10
  // squeeze-excite means (AVERAGE_POOL_2D over the whole image, or MEAN), 10 MUL, 14 ADD, 3
  // RESIZE_BILINEAR; its 22 RELU and 11 HARD_SWISH follow convolutions and fuse, and of its 11
  // LOGISTIC the one after the last ADD of each excite is fused, the final one too.
  EXPECT_EQ(count_layers(net, OpType::Conv), 54);
  EXPECT_EQ(count_layers(net, OpType::ConvTranspose), 1);
  EXPECT_EQ(count_layers(net, OpType::GlobalAveragePool), 10);
  EXPECT_EQ(count_layers(net, OpType::Mul), 10);
  EXPECT_EQ(count_layers(net, OpType::Add), 14);
  EXPECT_EQ(count_layers(net, OpType::Resize), 3);
  EXPECT_EQ(count_layers(net, OpType::Activation), 0);
  int sigmoid = 0, hard_swish = 0, relu = 0;
  for (const Layer& layer : net.layers) {
    sigmoid += layer.activation == Activation::Sigmoid;
    hard_swish += layer.activation == Activation::HardSwish;
    relu += layer.activation == Activation::Relu;
  }
  EXPECT_EQ(sigmoid, 11);
  EXPECT_EQ(hard_swish, 11);
  EXPECT_EQ(relu, 22);
  const Layer& last = net.layers.back();
  EXPECT_EQ(last.type, OpType::ConvTranspose);
  EXPECT_EQ(last.stride_h, 2);
  EXPECT_EQ(last.kernel_w, 2);
  ASSERT_EQ(net.inputs.size(), 1u);
  EXPECT_EQ(net.tensors[net.inputs[0]].shape, (Shape{1, 3, h, 256}));
  ASSERT_EQ(net.outputs.size(), 1u);
  EXPECT_EQ(net.tensors[net.outputs[0]].shape, (Shape{1, 1, h, 256}));
}

// The photograph as the model's input: RGB in [0, 1], resized to the model's size, NCHW.
std::vector<float> model_input(const cv::Mat& bgr, int h, int w) {
  cv::Mat rgb, small;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  cv::resize(rgb, small, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  std::vector<float> v(std::size_t(3) * h * w);
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        v[(std::size_t(c) * h + y) * w + x] = small.at<cv::Vec3b>(y, x)[c] / 255.0f;
  return v;
}

TEST_P(MediaPipeSelfie, GpuMatchesTheCpuReferenceOnPhotographsOfPeople) {
  const Network imported = import_tflite(path_);
  const Shape in = imported.tensors[imported.inputs[0]].shape;
  NetworkRuntime runtime(vkslam::test::context(), imported);
  // One photograph each keeps the test short: Eileen Collins (astronaut.png) for the square
  // model, the cameraman (camera.png, grey) for the landscape one.
  const bool landscape = std::string(GetParam()).find("landscape") != std::string::npos;
  for (const char* photo : {landscape ? "camera.png" : "astronaut.png"}) {
    SCOPED_TRACE(photo);
    const cv::Mat image = cv::imread(
        std::string("/usr/lib/python3/dist-packages/skimage/data/") + photo, cv::IMREAD_COLOR);
    if (image.empty())
      GTEST_SKIP() << photo << " not found (python3-skimage)";
    const std::vector<float> input = model_input(image, in.h, in.w);
    runtime.poison(0x7FC00000u);
    runtime.set_input(0, input);
    runtime.run();
    const std::vector<float> gpu = runtime.read_output(0);
    HostTensor host{in, std::vector<double>(input.begin(), input.end())};
    const std::vector<HostTensor> cpu = run_reference(runtime.network(), {host});
    const HostTensor& want = cpu[runtime.network().outputs[0]];
    ASSERT_EQ(want.data.size(), gpu.size());
    double worst = 0;
    int person = 0, disagree = 0;
    for (std::size_t i = 0; i < gpu.size(); ++i) {
      worst = std::max(worst, std::abs(double(gpu[i]) - want.data[i]));
      person += want.data[i] > 0.5;
      disagree += (gpu[i] > 0.5f) != (want.data[i] > 0.5);
    }
    EXPECT_LT(worst, 1e-3);  // a probability, after some 60 float32 layers
    EXPECT_LE(disagree, static_cast<int>(gpu.size()) / 1000);
    // Both photographs show one person filling a good part of the frame.
    const double fraction = double(person) / gpu.size();
    EXPECT_GT(fraction, 0.15) << photo;
    EXPECT_LT(fraction, 0.85) << photo;

    if (const char* dir = std::getenv("VKSLAM_TEST_OUTPUT_DIR")) {
      cv::Mat mask(in.h, in.w, CV_32F, const_cast<float*>(gpu.data())), big,
          overlay = image.clone();
      cv::resize(mask, big, image.size(), 0, 0, cv::INTER_LINEAR);
      for (int y = 0; y < image.rows; ++y)
        for (int x = 0; x < image.cols; ++x)
          if (big.at<float>(y, x) > 0.5f) {
            cv::Vec3b& p = overlay.at<cv::Vec3b>(y, x);
            p = cv::Vec3b(p[0] / 2, p[1] / 2, static_cast<std::uint8_t>(p[2] / 2 + 127));
          }
      const std::string stem = std::filesystem::path(GetParam()).stem().string();
      cv::imwrite(std::string(dir) + "/" + stem + "." +
                      std::filesystem::path(photo).stem().string() + ".overlay.png",
                  overlay);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models, MediaPipeSelfie,
                         ::testing::Values("selfie_segmentation.tflite",
                                           "selfie_segmentation_landscape.tflite"),
                         [](const auto& info) {
                           return std::string(info.param).find("landscape") != std::string::npos
                                      ? "Landscape"
                                      : "Square";
                         });

}  // namespace
}  // namespace vkslam::cnn
