// `vkslam fastslam-table`: the seed's Table V (fastslam2-opencl-fpga.txt) on this device: the
// mean time a step of each functional block at 16 .. 65536 particles over the built-in world,
// beside the seed's Arria 10 times and the FPGA model of the same blocks; table.md, table.json
// and a log-log plot.
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli/command.hpp"
#include "cli/number_list.hpp"
#include "fpga/fastslam_designs.hpp"
#include "slam/fastslam/episode.hpp"
#include "slam/viz/viz.hpp"
#include "util/error.hpp"
#include "util/files.hpp"
#include "vk/context.hpp"

namespace vkslam::cli {
namespace {

namespace sf = slam::fastslam;

struct TableOptions {
  std::string particles = "16,256,1024,4096,16384,65536";
  std::uint32_t steps = 500;
  std::string mode = "measurements";
  std::string out;
  bool quiet = false;
};

struct Row {
  std::uint32_t particles = 0;
  std::array<double, sf::kBlocks> measured{};  // FB1..FB6
  double measured_total = 0;
  double rmse_m = 0, distance_m = 0;
  std::optional<std::array<double, 6>> seed;  // FB1 FB3 FB4 FB5 FB6 total
  std::array<double, 6> model{};              // the same blocks
};

// A log-log plot of the total ms a step: this device, the seed's Arria 10, the FPGA model.
cv::Mat table_plot(const std::vector<Row>& rows, const std::string& device) {
  const int w = 800, h = 560, left = 70, right = 20, top = 40, bottom = 60;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  double lo = 1e9, hi = 1e-9;
  for (const Row& r : rows) {
    for (double v : {r.measured_total, r.model[5], r.seed ? (*r.seed)[5] : r.measured_total}) {
      if (v > 0) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
  }
  const double ylo = std::floor(std::log10(lo)), yhi = std::ceil(std::log10(hi));
  const double xlo = std::log10(rows.front().particles), xhi = std::log10(rows.back().particles);
  const auto px = [&](double particles, double ms) {
    const double fx = xhi > xlo ? (std::log10(particles) - xlo) / (xhi - xlo) : 0.5;
    const double fy = (std::log10(std::max(ms, 1e-9)) - ylo) / std::max(yhi - ylo, 1.0);
    return cv::Point(int(left + fx * (w - left - right)),
                     int(h - bottom - fy * (h - top - bottom)));
  };
  for (double e = ylo; e <= yhi; e += 1) {
    const cv::Point a = px(rows.front().particles, std::pow(10, e));
    cv::line(img, a, {w - right, a.y}, cv::Scalar(220, 220, 220), 1);
    char label[32];
    std::snprintf(label, sizeof(label), "%g ms", std::pow(10, e));
    cv::putText(img, label, {5, a.y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  for (const Row& r : rows) {
    const cv::Point a = px(r.particles, std::pow(10, ylo));
    cv::putText(img, std::to_string(r.particles), {a.x - 15, h - bottom + 18},
                cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  const auto series = [&](auto value, cv::Scalar colour, const std::string& name, int index) {
    cv::Point last(-1, -1);
    for (const Row& r : rows) {
      const double v = value(r);
      if (!(v > 0)) {
        continue;
      }
      const cv::Point p = px(r.particles, v);
      cv::circle(img, p, 4, colour, cv::FILLED, cv::LINE_AA);
      if (last.x >= 0) {
        cv::line(img, last, p, colour, 2, cv::LINE_AA);
      }
      last = p;
    }
    cv::putText(img, name, {left + 10, top + 18 * index}, cv::FONT_HERSHEY_SIMPLEX, 0.45, colour, 1,
                cv::LINE_AA);
  };
  series([](const Row& r) { return r.measured_total; }, cv::Scalar(0, 0, 220), "total, " + device,
         0);
  series([](const Row& r) { return r.seed ? (*r.seed)[5] : 0.0; }, cv::Scalar(0, 150, 0),
         "total, seed's Arria 10 SX660 (Table V)", 1);
  series([](const Row& r) { return r.model[5]; }, cv::Scalar(200, 90, 0),
         "total, FPGA model (Arria 10 SX660, 100 MHz)", 2);
  cv::putText(img, "FastSLAM 2.0: mean ms a step against particles (log-log)", {left, h - 18},
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return img;
}

int run(const TableOptions& o) {
  const std::vector<double> counts = parse_number_list(o.particles, 0, "--particles");
  std::vector<std::uint32_t> particles;
  for (double c : counts) {
    if (!(c >= 1 && c <= (1 << 20)) || c != std::floor(c)) {
      throw Error("--particles: " + std::to_string(c) + " is not a count in 1..1048576");
    }
    particles.push_back(std::uint32_t(c));
  }
  util::StagedDirectory out(o.out);
  vk::Context context;
  const sf::World world = sf::builtin_world();
  std::vector<Row> rows;
  for (std::uint32_t n : particles) {
    sf::EpisodeOptions options;
    options.filter.particles = n;
    options.steps = o.steps;
    options.mode = sf::parse_observation_mode(o.mode);
    options.progress = !o.quiet;
    const sf::EpisodeResult result = sf::run_episode(&context, world, options);
    Row row;
    row.particles = n;
    row.measured = result.mean_fb_ms();
    row.measured_total = result.mean_total_ms();
    row.rmse_m = result.rmse_m;
    row.distance_m = result.distance_m;
    row.seed = fpga::fastslam_table_v_ms(n);
    const auto designs = fpga::fastslam_designs(n, result.mean_matched, result.mean_new);
    for (std::size_t k = 0; k < designs.size(); ++k) {
      row.model[k] = fpga::model(designs[k]).time_ms;
      row.model[5] += row.model[k];
    }
    rows.push_back(row);
  }
  const std::string device = context.info().name;
  std::ostringstream md;
  md << "# FastSLAM 2.0, the seed's Table V on " << device << "\n\n"
     << "Mean ms a step over " << o.steps << " steps of the built-in world (" << o.mode
     << " mode). FB2 runs on the host in the seed and here; the seed's FPGA total leaves it "
        "out, and so do the seed and model columns. Seed: Arria 10 SX660 (Table V). Model: "
        "src/fpga/fastslam_designs.cpp at 100 MHz.\n\n"
     << "| particles | FB1 | FB2 (host) | FB3 | FB4 | FB5 | FB6 | total | seed FB1 | seed FB3 | "
        "seed FB4 | seed FB5 | seed FB6 | seed total | model FB1 | model FB3 | model FB4 | model "
        "FB5 | model FB6 | model total | RMSE / distance |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  nlohmann::json json = nlohmann::json::array();
  char cell[64];
  for (const Row& r : rows) {
    md << "| " << r.particles;
    for (int k = 0; k < sf::kBlocks; ++k) {
      std::snprintf(cell, sizeof(cell), " | %.3f", r.measured[k]);
      md << cell;
    }
    std::snprintf(cell, sizeof(cell), " | %.3f", r.measured_total);
    md << cell;
    for (int k = 0; k < 6; ++k) {
      if (r.seed) {
        std::snprintf(cell, sizeof(cell), " | %.2f", (*r.seed)[k]);
      } else {
        std::snprintf(cell, sizeof(cell), " | -");
      }
      md << cell;
    }
    for (int k = 0; k < 6; ++k) {
      std::snprintf(cell, sizeof(cell), " | %.3f", r.model[k]);
      md << cell;
    }
    std::snprintf(cell, sizeof(cell), " | %.2f%% |\n", 100 * r.rmse_m / r.distance_m);
    md << cell;
    nlohmann::json j;
    j["particles"] = r.particles;
    for (int k = 0; k < sf::kBlocks; ++k) {
      j["fb" + std::to_string(k + 1) + "_ms"] = r.measured[k];
    }
    j["total_ms"] = r.measured_total;
    j["device"] = device;
    j["rmse_m"] = r.rmse_m;
    j["distance_m"] = r.distance_m;
    const char* names[6] = {"fb1_ms", "fb3_ms", "fb4_ms", "fb5_ms", "fb6_ms", "total_ms"};
    nlohmann::json seed, model;
    for (int k = 0; k < 6; ++k) {
      if (r.seed) {
        seed[names[k]] = (*r.seed)[k];
      }
      model[names[k]] = r.model[k];
    }
    j["seed_arria10_sx660"] = r.seed ? seed : nlohmann::json(nullptr);
    j["fpga_model"] = model;
    json.push_back(j);
  }
  util::write_text_atomic(out.path() / "table.md", md.str());
  util::write_text_atomic(out.path() / "table.json", json.dump(2) + "\n");
  util::write_file_atomic(out.path() / "plot.png", slam::viz::encode_png(table_plot(rows, device)));
  out.commit();
  if (!o.quiet) {
    std::fputs(md.str().c_str(), stdout);
  }
  return 0;
}

const Registration registration{{
    "fastslam-table",
    "The FastSLAM 2.0 seed's Table V on this device: mean ms a step of each block at 16..65536 "
    "particles, beside the seed's Arria 10 and the FPGA model",
    [](CLI::App& app) {
      auto o = std::make_shared<TableOptions>();
      app.add_option("--particles", o->particles, "Particle counts, comma-separated")
          ->capture_default_str();
      app.add_option("--steps", o->steps, "Steps a run")
          ->check(CLI::Range(1u, 100000u))
          ->capture_default_str();
      app.add_option("--mode", o->mode, "measurements or images")
          ->check(CLI::IsMember({"images", "measurements"}))
          ->capture_default_str();
      app.add_option("--out", o->out, "Output folder: table.md, table.json, plot.png")->required();
      app.add_flag("--quiet", o->quiet, "No progress or table on the terminal");
      return [o] { return run(*o); };
    },
}};

}  // namespace
}  // namespace vkslam::cli
