// The int8 path on a real model: MediaPipe's selfie segmentation (scripts/fetch-models), int8
// calibrated on photographs without the test photograph, against fp32 on astronaut.png; and the
// GPU int8 run of the whole model against the CPU int8 reference, bit for bit. Active where the
// TFLite importer is built in; skipped where the model is not fetched.
#include <gtest/gtest.h>

#if __has_include("pipelines/cnn/tflite_import.hpp")
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "pipelines/cnn/quantization.hpp"
#include "pipelines/cnn/reference_int8.hpp"
#include "pipelines/cnn/runtime.hpp"
#include "pipelines/cnn/runtime_int8.hpp"
#include "pipelines/cnn/tflite_import.hpp"
#include "support/vulkan.hpp"

namespace vkslam::cnn {
namespace {

std::filesystem::path selfie_model() {
  std::filesystem::path cache;
  if (const char* dir = std::getenv("VKSLAM_MODEL_CACHE")) {
    cache = dir;
  } else if (const char* xdg = std::getenv("XDG_CACHE_HOME")) {
    cache = std::filesystem::path(xdg) / "vkslam/models";
  } else if (const char* home = std::getenv("HOME")) {
    cache = std::filesystem::path(home) / ".cache/vkslam/models";
  }
  return cache / "mediapipe-selfie-segmentation" / "selfie_segmentation.tflite";
}

const std::filesystem::path kPhotos = "/usr/lib/python3/dist-packages/skimage/data";

TEST(CnnInt8Models, SelfieSegmentationInt8AgreesWithFp32AndTheGpuWithTheCpu) {
  const auto path = selfie_model();
  if (!std::filesystem::exists(path)) {
    GTEST_SKIP() << path << " is absent: run scripts/fetch-models";
  }
  const cv::Mat photo = cv::imread((kPhotos / "astronaut.png").string(), cv::IMREAD_COLOR);
  if (photo.empty()) {
    GTEST_SKIP() << "astronaut.png not found (python3-skimage)";
  }
  const Network net = import_tflite(path);
  // Calibration: other photographs (people, animals, objects), never the test photograph.
  const auto calibration_dir =
      std::filesystem::temp_directory_path() / "vkslam_int8_selfie_calibration";
  std::filesystem::create_directories(calibration_dir);
  for (const char* name : {"camera.png", "chelsea.png", "coffee.png", "motorcycle_left.png"}) {
    std::filesystem::copy_file(kPhotos / name, calibration_dir / name,
                               std::filesystem::copy_options::overwrite_existing);
  }
  const QuantizedNetwork q = calibrate_from_folder(net, calibration_dir, preprocess_rgb_unit,
                                                   gpu_fp32_forward(vkslam::test::context()));
  std::filesystem::remove_all(calibration_dir);

  const Shape in = q.network.tensors[q.network.inputs[0]].shape;
  const std::vector<float> input = preprocess_rgb_unit(photo, in);
  NetworkRuntime fp32(vkslam::test::context(), net);
  fp32.set_input(0, input);
  fp32.run();
  const std::vector<float> want = fp32.read_output(0);

  Int8Runtime int8(vkslam::test::context(), q, Int8Schedule::Fused);
  int8.poison();
  const std::vector<float> got = int8.run({input})[0];
  ASSERT_EQ(got.size(), want.size());
  std::size_t agree = 0, person = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    agree += (got[i] > 0.5f) == (want[i] > 0.5f);
    person += want[i] > 0.5f;
  }
  const double agreement = static_cast<double>(agree) / got.size();
  std::printf(
      "selfie segmentation int8 vs fp32 on astronaut.png: %.2f%% of pixels agree "
      "(person %.1f%%)\n",
      100 * agreement, 100.0 * person / got.size());
  EXPECT_GE(agreement, 0.98);
  EXPECT_GT(person, got.size() / 10);

  // Bit for bit: the whole model on the CPU int8 reference.
  const Int8Values cpu = reference_int8(q, {input});
  EXPECT_EQ(got, int8_outputs(q, cpu)[0]);
}

}  // namespace
}  // namespace vkslam::cnn
#endif
