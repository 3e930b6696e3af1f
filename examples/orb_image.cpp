// ORB features of one image on the GPU, into cv::KeyPoint and a cv::Mat of descriptors, checked
// against cv::ORB on the same image (exit 1 unless every keypoint and descriptor is cv::ORB's),
// and drawn.
//   orb_image <image> [keypoints.png]
#include <vkslam/vkslam.hpp>

#include <cstdio>
#include <map>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <tuple>
#include <vector>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s <image> [keypoints.png]\n", argv[0]);
    return 2;
  }
  const cv::Mat image = cv::imread(argv[1], cv::IMREAD_GRAYSCALE);
  if (image.empty()) {
    std::fprintf(stderr, "orb_image: %s: cannot be read as an image\n", argv[1]);
    return 2;
  }
  try {
    vkslam::Context context;
    vkslam::OrbExtractorParams params;  // cv::ORB's defaults
    params.nfeatures = 1000;
    vkslam::OrbExtractor orb(context, image.cols, image.rows, params);
    const vkslam::OrbFeatureSet features = orb.detect_and_compute(image);
    const std::vector<cv::KeyPoint>& keypoints = features.keypoints;
    const cv::Mat& descriptors = features.descriptors;  // N x 32, CV_8U
    std::printf("%zu keypoints, descriptors %dx%d, %.2f ms on %s\n", keypoints.size(),
                descriptors.rows, descriptors.cols, orb.last_gpu_ms(),
                context.device().name.c_str());

    // The same parameters through OpenCV: the same keypoints (possibly in another order) with
    // the same descriptors.
    cv::Ptr<cv::ORB> reference = cv::ORB::create(params.nfeatures);
    std::vector<cv::KeyPoint> cv_keypoints;
    cv::Mat cv_descriptors;
    reference->detectAndCompute(image, cv::noArray(), cv_keypoints, cv_descriptors);
    std::map<std::tuple<int, float, float>, int> cv_index;  // (octave, x, y) -> row
    for (int i = 0; i < static_cast<int>(cv_keypoints.size()); ++i) {
      cv_index[{cv_keypoints[i].octave, cv_keypoints[i].pt.x, cv_keypoints[i].pt.y}] = i;
    }
    std::size_t identical = 0;
    for (int i = 0; i < static_cast<int>(keypoints.size()); ++i) {
      const auto found = cv_index.find({keypoints[i].octave, keypoints[i].pt.x, keypoints[i].pt.y});
      identical +=
          found != cv_index.end() &&
          cv::norm(descriptors.row(i), cv_descriptors.row(found->second), cv::NORM_HAMMING) == 0;
    }
    std::printf("cv::ORB: %zu keypoints; %zu of ours are among them with identical descriptors\n",
                cv_keypoints.size(), identical);
    const bool same = identical == keypoints.size() && identical == cv_keypoints.size();

    if (argc > 2) {
      cv::Mat drawn;
      cv::drawKeypoints(image, keypoints, drawn, cv::Scalar(0, 255, 0),
                        cv::DrawMatchesFlags::DRAW_RICH_KEYPOINTS);
      cv::imwrite(argv[2], drawn);
      std::printf("wrote %s\n", argv[2]);
    }
    return same ? 0 : 1;
  } catch (const vkslam::Error& e) {
    std::fprintf(stderr, "orb_image: %s\n", e.what());
    return 2;
  }
}
