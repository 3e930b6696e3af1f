#pragma once
// The small ONNX graphs written at test time by tests/data/cnn/make_onnx_models.py (with
// /usr/bin/python3 and python3-onnx), shared by the importer tests and the public-API tests.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace vkslam::test {

// The folder holding the generated models, or empty (with `why` set) when they cannot be made.
inline std::filesystem::path onnx_test_models(std::string& why) {
  static std::filesystem::path folder;
  static std::string failure;
  static bool tried = false;
  if (!tried) {
    tried = true;
    const std::filesystem::path out =
        std::filesystem::temp_directory_path() / ("vkslam-onnx-models-" + std::to_string(getpid()));
    const std::string command = "/usr/bin/python3 " VKSLAM_SOURCE_DIR
                                "/tests/data/cnn/make_onnx_models.py '" +
                                out.string() + "' > '" + out.string() + ".log' 2>&1";
    if (std::system(command.c_str()) == 0) {
      folder = out;
    } else {
      failure = "cannot write the test models with /usr/bin/python3 and python3-onnx (see " +
                out.string() + ".log)";
    }
  }
  why = failure;
  return folder;
}

}  // namespace vkslam::test
