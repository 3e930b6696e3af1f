// `vkslam render` and tools/offscreen_render run as a user would: the folder of PNGs they write
// from an orbit or a trajectory, and bad inputs (missing or corrupt volume, a bad poses line, an
// output folder that cannot be made) failing in one line with exit code 2 and writing nothing.
// The volume is written here byte by byte from docs/formats.md.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli.hpp"

namespace vkslam::test {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;
using testing::Not;

void expect_one_line(const std::string& err) {
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_TRUE(!err.empty() && err.back() == '\n') << err;
}

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(dir)) {
    names.push_back(fs::relative(e.path(), dir).string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

struct PngHeader {
  std::uint32_t width = 0, height = 0;
  int bit_depth = 0, colour_type = -1;
};

// The PNG signature and IHDR (PNG spec, section 11.2.2), straight from the bytes.
PngHeader png_header(const fs::path& path) {
  const std::string b = slurp(path);
  PngHeader h;
  if (b.size() < 29 || b.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0 || b.compare(12, 4, "IHDR") != 0) {
    return h;
  }
  auto be32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) {
      v = (v << 8) | static_cast<std::uint8_t>(b[at + i]);
    }
    return v;
  };
  h.width = be32(16);
  h.height = be32(20);
  h.bit_depth = static_cast<std::uint8_t>(b[24]);
  h.colour_type = static_cast<std::uint8_t>(b[25]);
  return h;
}

// An r^3 volume of 2 m holding a sphere of 0.5 m at its centre, in docs/formats.md's layout.
void write_sphere_volume(const fs::path& path, int r = 32) {
  const double size = 2.0, mu = 0.1, radius = 0.5;
  const std::string side = std::to_string(r);
  std::string bytes = "vkslam-tsdf 1\nresolution " + side + " " + side + " " + side + "\n";
  bytes +=
      "volume_size_m 2 2 2\n"
      "mu_m 0.1\n"
      "world_from_camera 1 0 0 1 0 1 0 1 0 0 1 0 0 0 0 1\n"
      "encoding uint32_le_int16_tsdf_uint16_weight\n"
      "end_header\n";
  for (int z = 0; z < r; ++z) {
    for (int y = 0; y < r; ++y) {
      for (int x = 0; x < r; ++x) {
        const double h = size / r;
        const double dx = (x + 0.5) * h - 1.0, dy = (y + 0.5) * h - 1.0, dz = (z + 0.5) * h - 1.0;
        const double sdf = std::sqrt(dx * dx + dy * dy + dz * dz) - radius;
        const auto units =
            static_cast<std::int16_t>(std::lround(std::clamp(sdf / mu, -1.0, 1.0) * 32766.0));
        const std::uint32_t voxel = static_cast<std::uint16_t>(units) | (1u << 16);
        for (int i = 0; i < 4; ++i) {
          bytes.push_back(static_cast<char>((voxel >> (8 * i)) & 0xFF));
        }
      }
    }
  }
  std::ofstream(path, std::ios::binary) << bytes;
}

// Five poses on the -z side of the sphere looking along +z, t = 1..5 s.
void write_poses(const fs::path& path) {
  std::ofstream out(path);
  out << "# timestamp tx ty tz qx qy qz qw\n";
  for (int i = 0; i < 5; ++i) {
    out << (i + 1) << ".0 " << 0.9 + 0.05 * i << " 1.0 -1.0 0 0 0 1\n";
  }
}

// The lines of a TUM file that are not comments.
std::vector<std::string> data_lines(const fs::path& path) {
  std::istringstream in(slurp(path));
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] != '#') {
      lines.push_back(line);
    }
  }
  return lines;
}

std::vector<std::string> view_files(int views, bool depth16) {
  std::vector<std::string> names;
  for (const char* kind : {"depth", "depth16", "normals", "shaded"}) {
    if (std::string(kind) == "depth16" && !depth16) {
      continue;
    }
    for (int i = 0; i < views; ++i) {
      char name[64];
      std::snprintf(name, sizeof(name), "%s_%04d.png", kind, i);
      names.push_back(name);
    }
  }
  names.push_back("poses.txt");
  names.push_back("render.json");
  std::sort(names.begin(), names.end());
  return names;
}

// Runs build/bin/offscreen_render as run_vkslam runs vkslam.
CommandResult run_tool(const std::vector<std::string>& args) {
  const TempDir capture;
  auto quote = [](const std::string& s) {
    std::string q = "'";
    for (char c : s) {
      q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    }
    return q + "'";
  };
  std::string command = quote(std::string(VKSLAM_BIN_DIR) + "/offscreen_render");
  for (const std::string& a : args) {
    command += " " + quote(a);
  }
  command += " </dev/null >" + quote((capture / "out").string()) + " 2>" +
             quote((capture / "err").string());
  const int status = std::system(command.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = slurp(capture / "out");
  r.err = slurp(capture / "err");
  return r;
}

TEST(RenderCli, OrbitWritesEveryViewAndItsPose) {
  const TempDir dir;
  write_sphere_volume(dir / "v.tsdf");
  const CommandResult r =
      run_vkslam({"render", "--volume", (dir / "v.tsdf").string(), "--out", (dir / "o").string(),
                  "--orbit", "4", "--width", "64", "--height", "48", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, Not(HasSubstr(kValidation)));
  EXPECT_THAT(r.out, HasSubstr("rendered 4 views (64x48)"));
  EXPECT_EQ(entries(dir.path()),
            (std::vector<std::string>{
                "o", "o/depth_0000.png", "o/depth_0001.png", "o/depth_0002.png", "o/depth_0003.png",
                "o/normals_0000.png", "o/normals_0001.png", "o/normals_0002.png",
                "o/normals_0003.png", "o/poses.txt", "o/render.json", "o/shaded_0000.png",
                "o/shaded_0001.png", "o/shaded_0002.png", "o/shaded_0003.png", "v.tsdf"}));
  for (const std::string& name : view_files(4, false)) {
    if (name.size() > 4 && name.substr(name.size() - 4) == ".png") {
      SCOPED_TRACE(name);
      const PngHeader h = png_header(dir / "o" / name);
      EXPECT_EQ(h.width, 64u);
      EXPECT_EQ(h.height, 48u);
      EXPECT_EQ(h.bit_depth, 8);
      EXPECT_EQ(h.colour_type, 2);  // RGB
    }
  }
  // The orbit's poses: 4 views at the fitted radius, all the same distance from the centre.
  const std::vector<std::string> lines = data_lines(dir / "o" / "poses.txt");
  ASSERT_EQ(lines.size(), 4u);
  double first_distance = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    std::istringstream fields(lines[i]);
    double t, x, y, z;
    fields >> t >> x >> y >> z;
    EXPECT_DOUBLE_EQ(t, static_cast<double>(i));
    const double d = std::sqrt((x - 1) * (x - 1) + (y - 1) * (y - 1) + (z - 1) * (z - 1));
    if (i == 0) {
      first_distance = d;
      EXPECT_LT(z, 1.0);  // view 0 on the -z side
    }
    EXPECT_NEAR(d, first_distance, 1e-6);
  }
  EXPECT_GT(first_distance, 0.5);
  const nlohmann::json j = nlohmann::json::parse(slurp(dir / "o" / "render.json"));
  EXPECT_EQ(j.at("views"), 4);
  EXPECT_EQ(j.at("width"), 64);
  EXPECT_EQ(j.at("height"), 48);
  EXPECT_NEAR(j.at("camera").at("fx").get<double>(), 481.2 * 64 / 640, 1e-4);
  EXPECT_NEAR(j.at("camera").at("cy").get<double>(), 239.5 * 48 / 480, 1e-4);
  EXPECT_EQ(j.at("light"), "camera");
}

TEST(RenderCli, PosesEveryKWithTurntableAndDepth16) {
  const TempDir dir;
  write_sphere_volume(dir / "v.tsdf");
  write_poses(dir / "traj.txt");
  const CommandResult r =
      run_vkslam({"render", "--volume", (dir / "v.tsdf").string(), "--out", (dir / "o").string(),
                  "--poses", (dir / "traj.txt").string(), "--every", "2", "--width", "64",
                  "--height", "48", "--fx", "60", "--turntable", "--depth16", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, Not(HasSubstr(kValidation)));
  const nlohmann::json summary = nlohmann::json::parse(r.out);
  EXPECT_EQ(summary.at("views"), 3);
  std::vector<std::string> want = view_files(3, true);
  want.push_back("turntable");
  for (const char* frame :
       {"turntable/frame_0000.png", "turntable/frame_0001.png", "turntable/frame_0002.png"}) {
    want.push_back(frame);
  }
  std::sort(want.begin(), want.end());
  EXPECT_EQ(entries(dir / "o"), want);
  const PngHeader depth16 = png_header(dir / "o" / "depth16_0001.png");
  EXPECT_EQ(depth16.bit_depth, 16);
  EXPECT_EQ(depth16.colour_type, 0);  // greyscale
  const PngHeader turntable = png_header(dir / "o" / "turntable" / "frame_0002.png");
  EXPECT_EQ(turntable.width, 3u * 64);
  EXPECT_EQ(turntable.height, 48u);
  // Every other pose, with its timestamp: 1, 3, 5.
  const std::vector<std::string> lines = data_lines(dir / "o" / "poses.txt");
  ASSERT_EQ(lines.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    std::istringstream fields(lines[i]);
    double t, x;
    fields >> t >> x;
    EXPECT_DOUBLE_EQ(t, 1.0 + 2 * i);
    EXPECT_NEAR(x, 0.9 + 0.1 * i, 1e-9);
  }
  const nlohmann::json j = nlohmann::json::parse(slurp(dir / "o" / "render.json"));
  EXPECT_NEAR(j.at("camera").at("fx").get<double>(), 60.0, 1e-6);
  EXPECT_NEAR(j.at("camera").at("fy").get<double>(), 48.0, 1e-4);  // 480 * 48 / 480
  // The sphere's front is 1.5 m ahead of the first camera: inside the depth colour range.
  EXPECT_LT(j.at("depth_range_m")[0].get<double>(), 1.5);
  EXPECT_GT(j.at("depth_range_m")[1].get<double>(), 1.5);
}

TEST(RenderCli, BadInputsFailInOneLineAndWriteNothing) {
  const TempDir dir;
  write_sphere_volume(dir / "v.tsdf");
  write_poses(dir / "traj.txt");
  std::string volume = slurp(dir / "v.tsdf");
  std::ofstream(dir / "magic.tsdf", std::ios::binary) << "not-a-volume 1\n" << volume.substr(14);
  std::ofstream(dir / "short.tsdf", std::ios::binary) << volume.substr(0, volume.size() - 100);
  std::ofstream(dir / "bad_line.txt") << "# poses\n1.0 1 1 -1 0 0 0 1\n2.0 1 1 -1 0 0 0\n";
  std::ofstream(dir / "a_file") << "x";
  write_sphere_volume(dir / "r12.tsdf", 12);  // a valid file; the kernels need a multiple of 8
  const std::vector<std::string> before = entries(dir.path());
  const std::string v = (dir / "v.tsdf").string(), out = (dir / "o").string();
  const std::string traj = (dir / "traj.txt").string();
  struct Case {
    std::vector<std::string> args;
    std::string names;  // what the message must name
  };
  const std::vector<Case> cases = {
      {{"--volume", (dir / "missing.tsdf").string(), "--out", out, "--orbit", "2"}, "missing.tsdf"},
      {{"--volume", (dir / "magic.tsdf").string(), "--out", out, "--orbit", "2"}, "magic.tsdf"},
      {{"--volume", (dir / "short.tsdf").string(), "--out", out, "--orbit", "2"}, "truncated"},
      {{"--volume", (dir / "r12.tsdf").string(), "--out", out, "--orbit", "2"}, "r12.tsdf"},
      {{"--volume", v, "--out", out, "--poses", (dir / "bad_line.txt").string()}, "bad_line.txt:3"},
      {{"--volume", v, "--out", out, "--poses", (dir / "missing.txt").string()}, "missing.txt"},
      {{"--volume", v, "--out", (dir / "a_file" / "o").string(), "--orbit", "2"}, "a_file"},
      {{"--volume", v, "--out", out}, "--orbit"},
      {{"--volume", v, "--out", out, "--orbit", "2", "--poses", traj}, "--poses"},
      {{"--volume", v, "--orbit", "2"}, "--out"},
      {{"--volume", v, "--out", out, "--orbit", "0"}, "--orbit"},
      {{"--volume", v, "--out", out, "--orbit", "2", "--width", "0"}, "--width"},
      {{"--volume", v, "--out", out, "--orbit", "2", "--elevation", "95"}, "--elevation"},
      {{"--volume", v, "--out", out, "--orbit", "2", "--fx", "-3"}, "fx"},
      {{"--volume", v, "--out", out, "--orbit", "2", "--depth-range", "2,1"}, "--depth-range"},
      {{"--volume", v, "--out", out, "--orbit", "2", "--light-position", "1,x,2"},
       "--light-position"},
      {{"--volume", v, "--out", out, "--orbit", "2", "--far", "0.1"}, "far plane"},
  };
  for (const Case& c : cases) {
    std::string joined;
    for (const std::string& a : c.args) {
      joined += " " + a;
    }
    SCOPED_TRACE(joined);
    std::vector<std::string> args{"render"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const CommandResult r = run_vkslam(args);
    EXPECT_EQ(r.exit_code, 2);
    expect_one_line(r.err);
    EXPECT_THAT(r.err, HasSubstr(c.names));
    EXPECT_THAT(r.err, HasSubstr("vkslam render"));
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(entries(dir.path()), before);
  }
}

TEST(RenderCli, FailedRerunKeepsTheEarlierResult) {
  const TempDir dir;
  write_sphere_volume(dir / "v.tsdf");
  const std::vector<std::string> args{"render",
                                      "--volume",
                                      (dir / "v.tsdf").string(),
                                      "--out",
                                      (dir / "o").string(),
                                      "--orbit",
                                      "2",
                                      "--width",
                                      "32",
                                      "--height",
                                      "24",
                                      "--quiet"};
  ASSERT_EQ(run_vkslam(args).exit_code, 0);
  const std::vector<std::string> first = entries(dir.path());
  std::ofstream(dir / "bad.txt") << "1.0 nan 1 -1 0 0 0 1\n";
  const CommandResult r = run_vkslam({"render", "--volume", (dir / "v.tsdf").string(), "--out",
                                      (dir / "o").string(), "--poses", (dir / "bad.txt").string()});
  EXPECT_EQ(r.exit_code, 2);
  expect_one_line(r.err);
  std::vector<std::string> want = first;
  want.push_back("bad.txt");
  std::sort(want.begin(), want.end());
  EXPECT_EQ(entries(dir.path()), want);
}

TEST(RenderCli, BenchPrintsTheMedianLastAndWritesNothing) {
  const TempDir dir;
  write_sphere_volume(dir / "v.tsdf");
  const CommandResult r = run_vkslam({"render", "--volume", (dir / "v.tsdf").string(), "--orbit",
                                      "1", "--width", "64", "--height", "48", "--bench", "3"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, Not(HasSubstr(kValidation)));
  EXPECT_THAT(r.out, testing::MatchesRegex("(.|\n)*\nmedian_ms=[0-9.]+\n$"));
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"v.tsdf"});
}

// tools/offscreen_render takes the same command line and writes the same images, and fails the
// same way under its own name.
TEST(RenderCli, OffscreenRenderToolWritesTheSameFolder) {
  ASSERT_TRUE(fs::exists(fs::path(VKSLAM_BIN_DIR) / "offscreen_render"))
      << "build the offscreen_render target (tools/offscreen_render)";
  const TempDir dir;
  write_sphere_volume(dir / "v.tsdf");
  const std::vector<std::string> common{"--volume",    (dir / "v.tsdf").string(),
                                        "--orbit",     "3",
                                        "--width",     "48",
                                        "--height",    "32",
                                        "--elevation", "35",
                                        "--quiet"};
  std::vector<std::string> cli{"render", "--out", (dir / "a").string()};
  cli.insert(cli.end(), common.begin(), common.end());
  std::vector<std::string> tool{"--out", (dir / "b").string()};
  tool.insert(tool.end(), common.begin(), common.end());
  ASSERT_EQ(run_vkslam(cli).exit_code, 0);
  const CommandResult r = run_tool(tool);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.err, Not(HasSubstr(kValidation)));
  ASSERT_EQ(entries(dir / "a"), entries(dir / "b"));
  for (const std::string& name : entries(dir / "a")) {
    if (name != "render.json") {  // holds times
      EXPECT_EQ(slurp(dir / "a" / name), slurp(dir / "b" / name)) << name;
    }
  }
  const CommandResult bad = run_tool(
      {"--volume", (dir / "none.tsdf").string(), "--out", (dir / "c").string(), "--orbit", "2"});
  EXPECT_EQ(bad.exit_code, 2);
  expect_one_line(bad.err);
  EXPECT_THAT(bad.err, HasSubstr("offscreen_render: "));
  EXPECT_THAT(bad.err, HasSubstr("none.tsdf"));
  EXPECT_FALSE(fs::exists(dir / "c"));
}

}  // namespace
}  // namespace vkslam::test
