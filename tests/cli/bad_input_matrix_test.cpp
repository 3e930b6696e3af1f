// The bad-input matrix (issue 8): for every subcommand, each kind of bad input it can be given
// (a missing file, an empty file, a truncated file, a corrupt header, an image of the wrong size
// or type, mismatched frame counts, an out-of-range option value, an unwritable output folder)
// gives exactly one line on stderr naming the input and what is wrong, exit code 2, and leaves
// no half-written output: every run writes into an output folder (or file) that already holds an
// earlier result, which must survive unchanged, and nothing else may appear beside the inputs.
//
// One row a case: the subcommand, the case, how its bad input is made (in a fresh folder, from
// a tiny synthetic sequence and what `vkslam kfusion` wrote for it) and a fragment the message
// must hold.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <string>
#include <vector>

#include "support/cli.hpp"

namespace vkslam::test {
namespace {

namespace fs = std::filesystem;
using Args = std::vector<std::string>;

// Made once, and only for the rows that need them: a 64x48 TUM sequence of 3 frames, and a
// kfusion run of it (volume.tsdf).
const TempDir& shared_dir() {
  static const TempDir dir;
  return dir;
}

const fs::path& sequence() {
  static const fs::path seq = [] {
    const fs::path path = shared_dir() / "seq";
    const CommandResult synth =
        run_vkslam({"synth", "--out", path.string(), "--frames", "3", "--width", "64", "--height",
                    "48", "--people", "0", "--motion", "xyz", "--quiet"});
    EXPECT_EQ(synth.exit_code, 0) << synth.err;
    return path;
  }();
  return seq;
}

const fs::path& volume() {
  static const fs::path file = [] {
    const fs::path run = shared_dir() / "run";
    const CommandResult kfusion =
        run_vkslam({"kfusion", "--dataset", sequence().string(), "--out", run.string(), "--quiet",
                    "--volume-resolution", "32"});
    EXPECT_EQ(kfusion.exit_code, 0) << kfusion.err;
    EXPECT_TRUE(fs::exists(run / "volume.tsdf"));
    return run / "volume.tsdf";
  }();
  return file;
}

constexpr const char* kEarlier = "an earlier result\n";

// A row's own folder: copies of the inputs it spoils, and out/ (a folder) and out.yml (a file)
// that hold an earlier result.
class Row {
 public:
  Row() {
    fs::create_directory(out());
    spit(out() / "earlier.txt", kEarlier);
    spit(out_file(), kEarlier);
  }
  const fs::path& dir() const { return dir_.path(); }
  fs::path operator/(const std::string& name) const { return dir_ / name; }
  fs::path out() const { return dir_ / "out"; }
  fs::path out_file() const { return dir_ / "out.yml"; }

  // A copy of the TUM sequence (without associations.txt, so rgb.txt and depth.txt are read).
  fs::path tum() const {
    const fs::path copy = dir_ / "seq";
    if (!fs::exists(copy)) {
      fs::copy(sequence(), copy, fs::copy_options::recursive);
      fs::remove(copy / "associations.txt");
    }
    return copy;
  }
  // The sorted files of a sequence's sub-folder.
  std::vector<fs::path> files(const std::string& sub) const {
    std::vector<fs::path> all;
    for (const fs::directory_entry& e : fs::directory_iterator(tum() / sub))
      all.push_back(e.path());
    std::sort(all.begin(), all.end());
    return all;
  }
  fs::path copy_of(const fs::path& from, const std::string& name) const {
    fs::copy_file(from, dir_ / name);
    return dir_ / name;
  }
  fs::path text(const std::string& name, const std::string& content) const {
    spit(dir_ / name, content);
    return dir_ / name;
  }
  fs::path image(const std::string& name, const cv::Mat& image) const {
    cv::imwrite((dir_ / name).string(), image);
    return dir_ / name;
  }
  // The first `keep` bytes of `from`, as `name`.
  fs::path truncated(const fs::path& from, const std::string& name, std::size_t keep) const {
    return text(name, slurp(from).substr(0, keep));
  }
  // A 64x48 8-bit colour image with corners to find.
  fs::path photo() const {
    cv::Mat image(48, 64, CV_8UC3);
    cv::randu(image, 0, 255);
    return this->image("photo.png", image);
  }
  // A path under a regular file: no one, root included, can create it.
  fs::path unwritable(const std::string& leaf = "out") const {
    spit(dir_ / "file.txt", "a file\n");
    return dir_ / "file.txt" / leaf;
  }

 private:
  TempDir dir_;
};

struct Case {
  std::string subcommand;
  std::string what;  // the kind of bad input
  std::function<Args(const Row&)> make;
  std::string expected;  // a fragment of the one line
};

std::string s(const fs::path& p) {
  return p.string();
}

Args kfusion(const fs::path& dataset, const Row& r, Args extra = {}) {
  Args args = {"kfusion", "--dataset",           s(dataset), "--out", s(r.out()),
               "--quiet", "--volume-resolution", "32"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}
Args orbvo(const fs::path& dataset, const Row& r, Args extra = {}) {
  Args args = {"orbvo", "--dataset", s(dataset), "--out", s(r.out()), "--quiet"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}
Args render(const fs::path& volume, const Row& r, Args extra = {}) {
  Args args = {"render",  "--volume", s(volume), "--out",    s(r.out()),
               "--quiet", "--width",  "32",      "--height", "24"};
  if (std::find(extra.begin(), extra.end(), "--poses") == extra.end()) {
    args.insert(args.end(), {"--orbit", "2"});
  }
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}
Args orb(const fs::path& image, const Row& r, Args extra = {}) {
  Args args = {"orb", s(image), "--out", s(r.out_file()), "--quiet"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}
Args segment(const fs::path& input, const std::string& model, const Row& r, Args extra = {}) {
  Args args = {"segment", s(input), "--model", model, "--out", s(r.out()), "--quiet"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}
Args fastslam(const Row& r, Args extra) {
  Args args = {"fastslam", "--mode", "measurements", "--particles", "16",
               "--steps",  "3",      "--quiet",      "--out",       s(r.out())};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}
Args fastslam_table(const Row& r, Args extra) {
  Args args = {"fastslam-table", "--steps", "2", "--quiet", "--out", s(r.out())};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

fs::path person_model() {
  return fs::path(VKSLAM_SOURCE_DIR) / "models/person/person_net.onnx";
}

// The depth image of frame 1, replaced by `image`.
fs::path spoil_depth(const Row& r, const cv::Mat& image) {
  const fs::path depth = r.files("depth")[1];
  cv::imwrite(depth.string(), image);
  return depth;
}

Args dsslam(const fs::path& dataset, const Row& r, Args extra = {}) {
  Args args = {"dsslam", "--dataset", s(dataset), "--out", s(r.out()), "--quiet"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}
Args dsslam_tables(const Row& r, Args extra = {}) {
  Args args = {"dsslam-tables", "--out", s(r.out()),  "--frames", "10",     "--width", "64",
               "--height",      "48",    "--methods", "none",     "--quiet"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

std::string tum_trajectory(int poses, double t0 = 1.0) {
  std::string text;
  for (int i = 0; i < poses; ++i)
    text += std::to_string(t0 + i) + " 0 0 0 0 0 0 1\n";
  return text;
}

const std::vector<Case>& matrix() {
  static const std::vector<Case> rows = {
      // ---- eval ---------------------------------------------------------------------------
      {"eval", "missing file",
       [](const Row& r) {
         return Args{"eval", "--gt", s(r / "none.txt"), "--est",
                     s(r.text("est.txt", tum_trajectory(3)))};
       },
       "none.txt"},
      {"eval", "empty file",
       [](const Row& r) {
         return Args{"eval", "--gt", s(r.text("gt.txt", "")), "--est",
                     s(r.text("est.txt", tum_trajectory(3)))};
       },
       "gt.txt"},
      {"eval", "truncated file",
       [](const Row& r) {
         return Args{"eval", "--gt", s(r.text("gt.txt", tum_trajectory(3) + "4.0 0 0 0 0")),
                     "--est", s(r.text("est.txt", tum_trajectory(3)))};
       },
       "gt.txt:4"},
      {"eval", "corrupt header",
       [](const Row& r) {
         return Args{"eval", "--gt", s(r.text("gt.txt", "timestamp x y z\n" + tum_trajectory(3))),
                     "--est", s(r.text("est.txt", tum_trajectory(3)))};
       },
       "gt.txt:1"},
      {"eval", "mismatched frame counts",
       [](const Row& r) {
         return Args{"eval", "--gt", s(r.text("gt.txt", tum_trajectory(3, 100.0))), "--est",
                     s(r.text("est.txt", tum_trajectory(3, 1.0)))};
       },
       "no estimated pose is within"},
      {"eval", "out-of-range option",
       [](const Row& r) {
         const fs::path est = r.text("est.txt", tum_trajectory(3));
         return Args{"eval", "--gt", s(est), "--est", s(est), "--delta", "0"};
       },
       "--delta"},
      // ---- synth --------------------------------------------------------------------------
      {"synth", "out-of-range option",
       [](const Row& r) {
         return Args{"synth", "--out", s(r.out()), "--frames", "0"};
       },
       "--frames"},
      {"synth", "out-of-range option",
       [](const Row& r) {
         return Args{"synth", "--out", s(r.out()), "--width", "100000"};
       },
       "--width"},
      {"synth", "unwritable output folder",
       [](const Row& r) {
         return Args{"synth",   "--out", s(r.unwritable()), "--frames", "1",
                     "--width", "32",    "--height",        "24",       "--quiet"};
       },
       "file.txt"},
      // ---- demo ---------------------------------------------------------------------------
      {"demo", "out-of-range option",
       [](const Row& r) {
         return Args{"demo", "--out", s(r.out()), "--frames", "0"};
       },
       "--frames"},
      {"demo", "unwritable output folder",
       [](const Row& r) {
         return Args{"demo",    "--out", s(r.unwritable()), "--frames", "2",
                     "--width", "64",    "--height",        "48"};
       },
       "file.txt"},
      // ---- fpga-model ---------------------------------------------------------------------
      {"fpga-model", "out-of-range option",
       [](const Row&) {
         return Args{"fpga-model", "--board", "no-such-board"};
       },
       "no-such-board"},
      {"fpga-model", "out-of-range option",
       [](const Row&) {
         return Args{"fpga-model", "--design", "no-such-design"};
       },
       "no-such-design"},
      // ---- kfusion ------------------------------------------------------------------------
      {"kfusion", "missing file", [](const Row& r) { return kfusion(r / "none", r); }, "none"},
      {"kfusion", "empty file",
       [](const Row& r) {
         spit(r.tum() / "rgb.txt", "");
         return kfusion(r.tum(), r);
       },
       "rgb.txt"},
      {"kfusion", "truncated file",
       [](const Row& r) {
         spit(r.tum() / "depth.txt", slurp(r.tum() / "depth.txt").substr(0, 40));
         return kfusion(r.tum(), r);
       },
       "depth.txt"},
      {"kfusion", "corrupt header",
       [](const Row& r) {
         const fs::path depth = r.files("depth")[1];
         std::string png = slurp(depth);
         png[1] = 'X';
         spit(depth, png);
         return kfusion(r.tum(), r);
       },
       "depth/"},
      {"kfusion", "truncated image",
       [](const Row& r) {
         const fs::path depth = r.files("depth")[1];
         spit(depth, slurp(depth).substr(0, 60));
         return kfusion(r.tum(), r);
       },
       "depth/"},
      {"kfusion", "wrong image size",
       [](const Row& r) {
         spoil_depth(r, cv::Mat(24, 32, CV_16UC1, cv::Scalar(5000)));
         return kfusion(r.tum(), r);
       },
       "32x24"},
      {"kfusion", "wrong image type",
       [](const Row& r) {
         spoil_depth(r, cv::Mat(48, 64, CV_8UC1, cv::Scalar(50)));
         return kfusion(r.tum(), r);
       },
       "8-bit"},
      {"kfusion", "mismatched frame counts",
       [](const Row& r) {
         return kfusion(r.tum(), r, {"--poses", s(r.text("poses.txt", tum_trajectory(1, 0.0)))});
       },
       "poses.txt"},
      {"kfusion", "out-of-range option",
       [](const Row& r) {
         return kfusion(r.tum(), r, {"--volume-resolution", "8"});
       },
       "--volume-resolution"},
      {"kfusion", "out-of-range option",
       [](const Row& r) {
         return kfusion(r.tum(), r, {"--camera", "1,2,3"});
       },
       "--camera"},
      {"kfusion", "unwritable output folder",
       [](const Row& r) {
         return Args{"kfusion", "--dataset",           s(r.tum()), "--out", s(r.unwritable()),
                     "--quiet", "--volume-resolution", "32"};
       },
       "file.txt"},
      {"kfusion", "empty file (.raw)",
       [](const Row& r) { return kfusion(r.text("seq.raw", ""), r); }, "seq.raw"},
      {"kfusion", "corrupt header (.raw)",
       [](const Row& r) {
         return kfusion(r.text("seq.raw", std::string("\0\0\0\0\x30\0\0\0", 8) + "xx"), r);
       },
       "seq.raw"},
      {"kfusion", "truncated file (.raw)",
       [](const Row& r) {
         return kfusion(r.text("seq.raw", std::string("\x40\0\0\0\x30\0\0\0", 8) + "xx"), r);
       },
       "seq.raw"},
      {"kfusion", "truncated file (ICL-NUIM)",
       [](const Row& r) {
         fs::create_directory(r / "icl");
         spit(r / "icl/scene_00_0000.depth", "1.0 1.0 1.0");
         cv::imwrite(s(r / "icl/scene_00_0000.png"), cv::Mat(480, 640, CV_8UC3, cv::Scalar(0)));
         return kfusion(r / "icl", r);
       },
       "scene_00_0000.depth"},
      // ---- orbvo --------------------------------------------------------------------------
      {"orbvo", "missing file", [](const Row& r) { return orbvo(r / "none", r); }, "none"},
      {"orbvo", "truncated file",
       [](const Row& r) {
         spit(r.tum() / "rgb.txt", slurp(r.tum() / "rgb.txt").substr(0, 40));
         return orbvo(r.tum(), r);
       },
       "rgb.txt"},
      {"orbvo", "wrong image size",
       [](const Row& r) {
         spoil_depth(r, cv::Mat(24, 32, CV_16UC1, cv::Scalar(5000)));
         return orbvo(r.tum(), r);
       },
       "32x24"},
      {"orbvo", "mismatched frame counts",
       [](const Row& r) {
         const fs::path rgb = r.files("rgb")[2];
         fs::remove(rgb);
         return orbvo(r.tum(), r);
       },
       "rgb/"},
      {"orbvo", "out-of-range option",
       [](const Row& r) {
         return orbvo(r.tum(), r, {"--nfeatures", "5"});
       },
       "--nfeatures"},
      {"orbvo", "unwritable output folder",
       [](const Row& r) {
         return Args{"orbvo", "--dataset", s(r.tum()), "--out", s(r.unwritable()), "--quiet"};
       },
       "file.txt"},
      // ---- render -------------------------------------------------------------------------
      {"render", "missing file", [](const Row& r) { return render(r / "none.tsdf", r); },
       "none.tsdf"},
      {"render", "empty file", [](const Row& r) { return render(r.text("v.tsdf", ""), r); },
       "v.tsdf"},
      {"render", "truncated file",
       [](const Row& r) { return render(r.truncated(volume(), "v.tsdf", 4000), r); }, "v.tsdf"},
      {"render", "corrupt header",
       [](const Row& r) {
         std::string bytes = slurp(volume());
         bytes.replace(bytes.find("resolution 32"), 13, "resolution 3x");
         return render(r.text("v.tsdf", bytes), r);
       },
       "v.tsdf:2"},
      {"render", "mismatched frame counts",
       [](const Row& r) {
         return render(volume(), r, {"--poses", s(r.text("poses.txt", "# no poses\n"))});
       },
       "poses.txt"},
      {"render", "truncated file (poses)",
       [](const Row& r) {
         return render(volume(), r,
                       {"--poses", s(r.text("poses.txt", tum_trajectory(2) + "3.0 0 0"))});
       },
       "poses.txt:3"},
      {"render", "out-of-range option",
       [](const Row& r) {
         return render(volume(), r, {"--elevation", "95"});
       },
       "--elevation"},
      {"render", "unwritable output folder",
       [](const Row& r) {
         return Args{"render",  "--volume", s(volume()), "--out", s(r.unwritable()), "--orbit", "1",
                     "--width", "32",       "--height",  "24",    "--quiet"};
       },
       "file.txt"},
      // ---- orb ----------------------------------------------------------------------------
      {"orb", "missing file", [](const Row& r) { return orb(r / "none.png", r); }, "none.png"},
      {"orb", "empty file", [](const Row& r) { return orb(r.text("a.png", ""), r); }, "a.png"},
      {"orb", "corrupt header",
       [](const Row& r) { return orb(r.text("a.png", "\x89PNX this is no image"), r); }, "a.png"},
      {"orb", "truncated file",
       [](const Row& r) { return orb(r.truncated(r.photo(), "a.png", 60), r); }, "a.png"},
      {"orb", "wrong image type",
       [](const Row& r) { return orb(r.image("a.png", cv::Mat(48, 64, CV_16UC1)), r); }, "8-bit"},
      {"orb", "corrupt header (keypoints)",
       [](const Row& r) {
         return orb(r.photo(), r,
                    {"--keypoints", s(r.text("k.yml", "%YAML:1.0\nkeypoints: [1, [2\n"))});
       },
       "k.yml"},
      // Found by fuzz_orb_keypoints: OpenCV 4.6's XML parser crashes (a null dereference) on an
      // unquoted attribute value; read_keypoints refuses such XML before OpenCV reads it.
      {"orb", "corrupt header (keypoints XML)",
       [](const Row& r) {
         return orb(r.photo(), r, {"--keypoints", s(r.text("k.yml", "<?xml n=\r2.0\""))});
       },
       "k.yml: malformed XML"},
      {"orb", "empty file (keypoints)",
       [](const Row& r) {
         return orb(r.photo(), r, {"--keypoints", s(r.text("k.yml", ""))});
       },
       "k.yml"},
      {"orb", "out-of-range option",
       [](const Row& r) {
         return orb(r.photo(), r, {"--levels", "0"});
       },
       "--levels"},
      {"orb", "unwritable output folder",
       [](const Row& r) {
         return Args{"orb", s(r.photo()), "--out", s(r.unwritable("k.yml")), "--quiet"};
       },
       "file.txt"},
      // ---- segment ------------------------------------------------------------------------
      {"segment", "missing file",
       [](const Row& r) { return segment(r / "none.png", "builtin:person", r); }, "none.png"},
      {"segment", "empty file",
       [](const Row& r) { return segment(r.text("a.png", ""), "builtin:person", r); }, "a.png"},
      {"segment", "corrupt header",
       [](const Row& r) {
         return segment(r.text("a.png", "\x89PNX this is no image"), "builtin:person", r);
       },
       "a.png"},
      {"segment", "missing file (model)",
       [](const Row& r) { return segment(r.photo(), s(r / "none.onnx"), r); }, "none.onnx"},
      {"segment", "empty file (model)",
       [](const Row& r) { return segment(r.photo(), s(r.text("m.onnx", "")), r); }, "m.onnx"},
      {"segment", "truncated file (model)",
       [](const Row& r) {
         return segment(r.photo(), s(r.truncated(person_model(), "m.onnx", 5000)), r);
       },
       "m.onnx"},
      {"segment", "corrupt header (model card)",
       [](const Row& r) {
         const fs::path model = r.copy_of(person_model(), "m.onnx");
         r.text("m.onnx.json", "{\"mean\": [1, 2");
         return segment(r.photo(), s(model), r);
       },
       "m.onnx.json"},
      {"segment", "out-of-range option (model card)",
       [](const Row& r) {
         const fs::path model = r.copy_of(person_model(), "m.onnx");
         r.text("m.onnx.json", "{\"channels\": \"rgba\"}");
         return segment(r.photo(), s(model), r);
       },
       "channels"},
      // Any image OpenCV decodes is made 8-bit colour and resized to the network's input, so
      // segment has no wrong size or type; an input folder without images is its empty case.
      {"segment", "empty folder",
       [](const Row& r) {
         fs::create_directory(r / "images");
         return segment(r / "images", "builtin:person", r);
       },
       "images: no .png"},
      {"segment", "out-of-range option",
       [](const Row& r) {
         return segment(r.photo(), "builtin:person", r, {"--precision", "int4"});
       },
       "--precision"},
      {"segment", "unwritable output folder",
       [](const Row& r) {
         return Args{"segment", s(r.photo()),      "--model", "builtin:person",
                     "--out",   s(r.unwritable()), "--quiet"};
       },
       "file.txt"},
      // ---- fastslam -----------------------------------------------------------------------
      {"fastslam", "missing file",
       [](const Row& r) {
         return fastslam(r, {"--world", s(r / "none.json")});
       },
       "none.json"},
      {"fastslam", "empty file",
       [](const Row& r) {
         return fastslam(r, {"--world", s(r.text("w.json", ""))});
       },
       "w.json"},
      {"fastslam", "truncated file",
       [](const Row& r) {
         return fastslam(r, {"--world", s(r.text("w.json", "{\"room\": [4, 3], \"landm"))});
       },
       "w.json"},
      {"fastslam", "corrupt header",
       [](const Row& r) {
         return fastslam(r, {"--world", s(r.text("w.json", "{\"room\": \"big\"}"))});
       },
       "room"},
      {"fastslam", "out-of-range option",
       [](const Row& r) {
         return fastslam(r, {"--particles", "0"});
       },
       "--particles"},
      {"fastslam", "unwritable output folder",
       [](const Row& r) {
         return Args{"fastslam", "--mode", "measurements", "--particles", "16",
                     "--steps",  "3",      "--quiet",      "--out",       s(r.unwritable())};
       },
       "file.txt"},
      // ---- fastslam-table -----------------------------------------------------------------
      {"fastslam-table", "out-of-range option",
       [](const Row& r) {
         return fastslam_table(r, {"--particles", "16,abc"});
       },
       "--particles"},
      {"fastslam-table", "out-of-range option",
       [](const Row& r) {
         return fastslam_table(r, {"--particles", "0"});
       },
       "--particles"},
      {"fastslam-table", "out-of-range option",
       [](const Row& r) {
         return fastslam_table(r, {"--steps", "0"});
       },
       "--steps"},
      {"fastslam-table", "unwritable output folder",
       [](const Row& r) {
         return Args{"fastslam-table", "--particles",    "16", "--steps", "2", "--quiet",
                     "--out",          s(r.unwritable())};
       },
       "file.txt"},
      // ---- dsslam -------------------------------------------------------------------------
      {"dsslam", "missing file", [](const Row& r) { return dsslam(r / "none", r); }, "none"},
      {"dsslam", "empty file",
       [](const Row& r) {
         spit(r.tum() / "rgb.txt", "");
         return dsslam(r.tum(), r);
       },
       "rgb.txt"},
      {"dsslam", "truncated file",
       [](const Row& r) {
         spit(r.tum() / "depth.txt", slurp(r.tum() / "depth.txt").substr(0, 40));
         return dsslam(r.tum(), r);
       },
       "depth.txt"},
      {"dsslam", "corrupt header",
       [](const Row& r) {
         const fs::path depth = r.files("depth")[1];
         std::string png = slurp(depth);
         png[1] = 'X';
         spit(depth, png);
         return dsslam(r.tum(), r);
       },
       "depth/"},
      {"dsslam", "wrong image size",
       [](const Row& r) {
         spoil_depth(r, cv::Mat(24, 32, CV_16UC1, cv::Scalar(5000)));
         return dsslam(r.tum(), r);
       },
       "32x24"},
      {"dsslam", "mismatched frame counts (oracle masks)",
       [](const Row& r) {
         fs::remove(r.files("mask")[1]);
         return dsslam(r.tum(), r, {"--segmentation", "oracle"});
       },
       "mask"},
      {"dsslam", "out-of-range option",
       [](const Row& r) {
         return dsslam(r.tum(), r, {"--moving-threshold", "-1"});
       },
       "--moving-threshold"},
      {"dsslam", "missing model file",
       [](const Row& r) {
         return dsslam(r.tum(), r, {"--segmentation", s(r / "none.onnx")});
       },
       "none.onnx"},
      {"dsslam", "unwritable output folder",
       [](const Row& r) {
         return Args{"dsslam", "--dataset", s(r.tum()), "--out", s(r.unwritable()), "--quiet"};
       },
       "file.txt"},
      // ---- dsslam-tables ------------------------------------------------------------------
      {"dsslam-tables", "out-of-range option",
       [](const Row& r) {
         return dsslam_tables(r, {"--frames", "5"});
       },
       "--frames"},
      {"dsslam-tables", "out-of-range option",
       [](const Row& r) {
         return dsslam_tables(r, {"--sequences", "walking_nowhere"});
       },
       "walking_nowhere"},
      {"dsslam-tables", "missing model file",
       [](const Row& r) {
         return dsslam_tables(r, {"--methods", "fp32", "--model", s(r / "none.onnx")});
       },
       "none.onnx"},
      {"dsslam-tables", "unwritable output folder",
       [](const Row& r) {
         return Args{"dsslam-tables", "--out", s(r.unwritable()), "--frames", "10", "--quiet"};
       },
       "file.txt"},
      // ---- devices, version: no inputs but their arguments --------------------------------
      {"devices", "out-of-range option",
       [](const Row&) {
         return Args{"devices", "extra"};
       },
       "extra"},
      {"version", "out-of-range option",
       [](const Row&) {
         return Args{"version", "extra"};
       },
       "extra"},
  };
  return rows;
}

std::set<fs::path> tree(const fs::path& dir) {
  std::set<fs::path> all;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(dir))
    all.insert(e.path());
  return all;
}

// One test a subcommand (its rows in turn), so that ctest runs them side by side.
class BadInputMatrix : public testing::TestWithParam<std::string> {};

TEST_P(BadInputMatrix, EveryCaseIsOneLineExitCode2AndLeavesEarlierResults) {
  int rows = 0;
  for (const Case& c : matrix()) {
    if (c.subcommand != GetParam())
      continue;
    ++rows;
    SCOPED_TRACE(c.subcommand + ": " + c.what);
    const Row row;
    const Args args = c.make(row);
    const std::set<fs::path> before = tree(row.dir());
    const CommandResult r = run_vkslam(args);
    expect_one_line_error(r, c.expected);
    EXPECT_THAT(r.err, testing::HasSubstr("vkslam " + c.subcommand)) << "names the subcommand";
    EXPECT_EQ(slurp(row.out() / "earlier.txt"), kEarlier);
    EXPECT_EQ(slurp(row.out_file()), kEarlier);
    EXPECT_EQ(tree(row.dir()), before) << "a failed run left or removed files";
  }
  EXPECT_GT(rows, 0);
}

std::vector<std::string> subcommands() {
  std::vector<std::string> names;
  for (const Case& c : matrix())
    if (std::find(names.begin(), names.end(), c.subcommand) == names.end())
      names.push_back(c.subcommand);
  return names;
}

INSTANTIATE_TEST_SUITE_P(Subcommands, BadInputMatrix, testing::ValuesIn(subcommands()),
                         [](const testing::TestParamInfo<std::string>& info) {
                           std::string name = info.param;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

// Every subcommand `vkslam --help` lists has rows.
TEST(BadInputMatrixRows, CoverEverySubcommand) {
  const CommandResult help = run_vkslam({"--help"});
  ASSERT_EQ(help.exit_code, 0);
  const std::string list = help.out.substr(help.out.find("Subcommands:"));
  std::set<std::string> listed;
  for (const std::string& line : lines_of(list)) {
    if (line.rfind("  ", 0) == 0 && line.size() > 2 && line[2] != ' ')
      listed.insert(line.substr(2, line.find(' ', 2) - 2));
  }
  std::set<std::string> covered;
  for (const Case& c : matrix())
    covered.insert(c.subcommand);
  EXPECT_EQ(listed, covered);
}

}  // namespace
}  // namespace vkslam::test
