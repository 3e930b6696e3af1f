#pragma once
// The small ONNX graphs written at test time by tests/data/cnn/make_onnx_models.py (with
// /usr/bin/python3 and python3-onnx), shared by the importer tests and the public-API tests.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace vkslam::test {

// The models of one test process, written on first use and removed when the process exits.
// ctest runs every test in a process of its own, so leaving them would leave a folder a test.
struct OnnxTestModels {
  std::filesystem::path folder;
  std::string failure;

  OnnxTestModels() {
    const std::filesystem::path out =
        std::filesystem::temp_directory_path() / ("vkslam-onnx-models-" + std::to_string(getpid()));
    log_ = out.string() + ".log";
    const std::string command = "/usr/bin/python3 " VKSLAM_SOURCE_DIR
                                "/tests/data/cnn/make_onnx_models.py '" +
                                out.string() + "' > '" + log_.string() + "' 2>&1";
    if (std::system(command.c_str()) == 0) {
      folder = out;
    } else {
      failure = "cannot write the test models with /usr/bin/python3 and python3-onnx (see " +
                log_.string() + ")";
    }
  }
  ~OnnxTestModels() {
    // The log stays where a failure message points at it.
    if (!folder.empty()) {
      std::error_code ignored;
      std::filesystem::remove_all(folder, ignored);
      std::filesystem::remove(log_, ignored);
    }
  }
  OnnxTestModels(const OnnxTestModels&) = delete;
  OnnxTestModels& operator=(const OnnxTestModels&) = delete;

 private:
  std::filesystem::path log_;
};

// The folder holding the generated models, or empty (with `why` set) when they cannot be made.
inline std::filesystem::path onnx_test_models(std::string& why) {
  static const OnnxTestModels models;
  why = models.failure;
  return models.folder;
}

}  // namespace vkslam::test
