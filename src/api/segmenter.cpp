#include "vkslam/segmenter.hpp"

#include "api/access.hpp"
#include "slam/segmentation/model_segmenter.hpp"
#include "slam/segmentation/segmentation_run.hpp"

namespace vkslam {
namespace {

constexpr const char* kInternal = "segmentation: ";
constexpr const char* kFront = "Segmenter: ";

std::vector<cv::Mat> checked_calibration(const std::vector<cv::Mat>& images) {
  std::vector<cv::Mat> out;
  const std::size_t n = std::min(images.size(), slam::kMaxCalibrationImages);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = i * images.size() / n;
    const cv::Mat& image = images[k];
    if (image.empty() || image.depth() != CV_8U ||
        (image.channels() != 1 && image.channels() != 3 && image.channels() != 4)) {
      throw Error("Segmenter: calibration image " + std::to_string(k) +
                  " must be a non-empty 8-bit grey, BGR or BGRA image, got " +
                  (image.empty() ? std::string("an empty one") : cv::typeToString(image.type())));
    }
    out.push_back(image);
  }
  return out;
}

}  // namespace

Segmenter::Segmenter(Context& context, const std::string& model_spec,
                     const SegmenterParams& params) {
  const cnn::Precision precision =
      params.precision == SegmenterPrecision::Int8 ? cnn::Precision::Int8 : cnn::Precision::Fp32;
  if (precision == cnn::Precision::Int8 && params.calibration_images.empty()) {
    throw Error(
        "Segmenter: int8 precision needs calibration images (SegmenterParams::"
        "calibration_images)");
  }
  impl_ = detail::with_front_name(kInternal, kFront, [&] {
    return std::make_unique<slam::ModelSegmenter>(
        detail::ContextAccess::runtime(context), slam::load_segmentation_model(model_spec),
        precision, checked_calibration(params.calibration_images));
  });
}

Segmenter::~Segmenter() = default;

Segmentation Segmenter::segment(const cv::Mat& image) {
  if (image.empty()) {
    throw Error("Segmenter: the image is empty");
  }
  if (image.type() != CV_8UC1 && image.type() != CV_8UC3 && image.type() != CV_8UC4) {
    throw Error(
        "Segmenter: the image must be 8-bit grey, BGR or BGRA (CV_8UC1, CV_8UC3 or CV_8UC4), "
        "got " +
        cv::typeToString(image.type()));
  }
  const cnn::Segmentation s =
      detail::with_front_name(kInternal, kFront, [&] { return impl_->segment(image); });
  Segmentation out;
  out.classes = s.classes;
  if (impl_->model().person()) {
    out.person_probability = s.person_probability;
    out.person_mask = slam::person_mask(s, impl_->model());
  }
  return out;
}

const std::string& Segmenter::model_spec() const {
  return impl_->model().spec;
}
std::string Segmenter::description() const {
  return impl_->model().description;
}
std::vector<std::string> Segmenter::labels() const {
  return impl_->model().labels;
}
bool Segmenter::has_person() const {
  return impl_->model().person();
}
bool Segmenter::random_weights() const {
  return impl_->model().random_weights;
}
std::string Segmenter::missing_card_notice() const {
  return impl_->model().missing_card_notice;
}
SegmenterPrecision Segmenter::precision() const {
  return impl_->precision() == cnn::Precision::Int8 ? SegmenterPrecision::Int8
                                                    : SegmenterPrecision::Fp32;
}
int Segmenter::input_width() const {
  return impl_->input_shape().w;
}
int Segmenter::input_height() const {
  return impl_->input_shape().h;
}
double Segmenter::last_gpu_ms() const {
  return impl_->last_gpu_ms();
}
GraphInfo Segmenter::graph() const {
  return detail::describe_graph(impl_->graph());
}

}  // namespace vkslam
