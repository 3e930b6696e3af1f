#include "slam/dsslam/dsslam_tables.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <utility>

#include "slam/datasets/dataset.hpp"
#include "slam/synthetic/synthetic_sequence.hpp"
#include "slam/viz/viz.hpp"
#include "util/error.hpp"
#include "util/files.hpp"
#include "util/stats.hpp"
#include "vk/context.hpp"

namespace vkslam::slam::dsslam {
namespace {

namespace fs = std::filesystem;

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.4f", v);
  return text;
}

// Seconds up to two minutes, then minutes.
std::string duration(double s) {
  char text[32];
  if (s < 120) {
    std::snprintf(text, sizeof(text), "%.0f s", s);
  } else {
    std::snprintf(text, sizeof(text), "%.1f min", s / 60.0);
  }
  return text;
}

std::string percent(double share) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f%%", 100.0 * share);
  return text;
}

nlohmann::json stats_json(const ErrorStatistics& s) {
  return {{"rmse", s.rmse_m}, {"mean", s.mean_m}, {"median", s.median_m}, {"std", s.std_m}};
}

template <typename T>
std::vector<T> chosen(const std::vector<T>& all, const std::vector<std::string>& names,
                      const char* what, const auto& name_of) {
  if (names.empty()) {
    return all;
  }
  std::vector<T> out;
  for (const std::string& n : names) {
    if (std::count(names.begin(), names.end(), n) > 1) {
      throw Error(std::string(what) + " " + n + ": named twice");
    }
    const auto it =
        std::find_if(all.begin(), all.end(), [&](const T& t) { return name_of(t) == n; });
    if (it == all.end()) {
      std::string known;
      for (const T& t : all) {
        known += (known.empty() ? "" : ", ") + name_of(t);
      }
      throw Error(std::string(what) + " " + n + ": unknown (have " + known + ")");
    }
    out.push_back(*it);
  }
  return out;
}

const std::map<std::string, std::string>& method_labels() {
  static const std::map<std::string, std::string> labels{
      {"none", "no filtering"},
      {"oracle", "DS-SLAM, ground-truth masks"},
      {"fp32", "DS-SLAM, network fp32"},
      {"int8", "DS-SLAM, network int8"},
      {"empty", "no filtering, in the same world without its people"}};
  return labels;
}

// The sequences and methods the entries hold, each in its first entry's order.
std::pair<std::vector<std::string>, std::vector<std::string>> sequences_and_methods(
    const std::vector<TableEntry>& entries) {
  std::vector<std::string> sequences, methods;
  for (const TableEntry& e : entries) {
    if (std::find(sequences.begin(), sequences.end(), e.sequence) == sequences.end()) {
      sequences.push_back(e.sequence);
    }
    if (std::find(methods.begin(), methods.end(), e.method) == methods.end()) {
      methods.push_back(e.method);
    }
  }
  return {sequences, methods};
}

}  // namespace

const std::vector<TableSequence>& table_sequences() {
  using synth::Motion;
  using synth::PeopleAction;
  static const std::vector<TableSequence> all{
      {"walking_xyz", Motion::Xyz, PeopleAction::Pacing},
      {"walking_static", Motion::Static, PeopleAction::Pacing},
      {"walking_rpy", Motion::Rpy, PeopleAction::Pacing},
      {"walking_halfsphere", Motion::Halfsphere, PeopleAction::Pacing},
      {"sitting_static", Motion::Static, PeopleAction::Sitting}};
  return all;
}

const std::vector<std::string>& table_methods() {
  static const std::vector<std::string> all{"none", "oracle", "fp32", "int8", "empty"};
  return all;
}

std::vector<TableEntry> run_dsslam_tables(const TablesOptions& options, const fs::path& out_dir) {
  const auto sequences = chosen(table_sequences(), options.sequences, "--sequences",
                                [](const TableSequence& s) { return s.name; });
  const auto methods =
      chosen(table_methods(), options.methods, "--methods", [](const std::string& m) { return m; });
  util::StagedDirectory out(out_dir);
  const auto sequence_dir = [&](const TableSequence& s, std::uint32_t seed) {
    return options.seeds > 1 ? s.name + "_seed" + std::to_string(seed) : s.name;
  };
  // "empty" runs each world again with no one in it: the same room, camera path and noise.
  const bool empty_rooms = std::find(methods.begin(), methods.end(), "empty") != methods.end();
  const std::string empty_suffix = "_empty";
  // Without its people a world is its camera path's: walking_static's and sitting_static's are one
  // world (byte for byte), rendered and run once; the later sequence links to the earlier's.
  std::vector<std::optional<std::size_t>> empty_twin(sequences.size());
  std::size_t twins = 0;
  for (std::size_t i = 0; i < sequences.size(); ++i) {
    for (std::size_t j = 0; j < i && !empty_twin[i]; ++j) {
      if (sequences[j].motion == sequences[i].motion) {
        empty_twin[i] = j;
        ++twins;
      }
    }
  }
  const std::size_t worlds = std::size_t{options.seeds} * sequences.size();
  const std::size_t empty_worlds = empty_rooms ? worlds - options.seeds * twins : 0;
  const std::size_t runs = worlds * (methods.size() - (empty_rooms ? 1 : 0)) + empty_worlds;
  // One line a step: which of how many, and the time left at the pace of the steps done so far.
  const auto announce = [&](const char* phase, std::size_t done, std::size_t total,
                            std::chrono::steady_clock::time_point since, const std::string& what) {
    if (options.quiet) {
      return;
    }
    const double in_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
    if (done == 0) {
      std::fprintf(stderr, "dsslam-tables: %s 1 of %zu: %s\n", phase, total, what.c_str());
      return;
    }
    const double left_s = in_s / static_cast<double>(done) * static_cast<double>(total - done);
    std::fprintf(stderr, "dsslam-tables: %s %zu of %zu: %s (%s in, about %s left)\n", phase,
                 done + 1, total, what.c_str(), duration(in_s).c_str(), duration(left_s).c_str());
  };
  std::vector<TableEntry> entries;
  {
    const auto rendering_started = std::chrono::steady_clock::now();
    std::size_t rendered = 0;
    const std::size_t renders = worlds + empty_worlds;
    vk::Context context;
    for (std::uint32_t seed = options.seed; seed < options.seed + options.seeds; ++seed) {
      for (std::size_t i = 0; i < sequences.size(); ++i) {
        const TableSequence& s = sequences[i];
        synth::WorldConfig world;
        world.camera.width = options.width;
        world.camera.height = options.height;
        world.camera.fx = 481.2 * options.width / 640.0;
        world.camera.fy = 480.0 * options.height / 480.0;
        world.camera.cx = (options.width - 1) / 2.0;
        world.camera.cy = (options.height - 1) / 2.0;
        world.frames = options.frames;
        world.seed = seed;
        world.people = 2;
        world.motion = s.motion;
        world.people_action = s.action;
        world.clothes = options.clothes;
        world.walls = options.walls;
        world.noise = true;
        announce("rendering", rendered++, renders, rendering_started, sequence_dir(s, seed));
        write_synthetic_sequence(context, world, out.path() / "sequences" / sequence_dir(s, seed),
                                 options.quiet);
        if (empty_rooms && empty_twin[i]) {
          fs::create_directory_symlink(
              sequence_dir(sequences[*empty_twin[i]], seed) + empty_suffix,
              out.path() / "sequences" / (sequence_dir(s, seed) + empty_suffix));
        } else if (empty_rooms) {
          world.people = 0;
          announce("rendering", rendered++, renders, rendering_started,
                   sequence_dir(s, seed) + " without its people");
          write_synthetic_sequence(
              context, world, out.path() / "sequences" / (sequence_dir(s, seed) + empty_suffix),
              options.quiet);
        }
      }
    }
  }
  const auto runs_started = std::chrono::steady_clock::now();
  std::size_t ran = 0;
  for (std::uint32_t seed = options.seed; seed < options.seed + options.seeds; ++seed) {
    for (std::size_t i = 0; i < sequences.size(); ++i) {
      const TableSequence& s = sequences[i];
      const std::string name = sequence_dir(s, seed);
      const auto dataset = open_dataset(out.path() / "sequences" / name);
      for (const std::string& m : methods) {
        if (m == "empty" && empty_twin[i]) {
          const TableSequence& twin = sequences[*empty_twin[i]];
          const auto twins_run = std::find_if(entries.begin(), entries.end(), [&](const auto& e) {
            return e.sequence == twin.name && e.seed == seed && e.method == m;
          });
          TableEntry entry = *twins_run;
          entry.sequence = s.name;
          entries.push_back(entry);
          fs::create_directories(out.path() / "runs" / name);
          fs::create_directory_symlink(fs::path("..") / sequence_dir(twin, seed) / m,
                                       out.path() / "runs" / name / m);
          continue;
        }
        DsslamRunOptions run = options.run;
        run.quiet = options.quiet;
        run.dense = false;
        if (m == "none" || m == "oracle") {
          run.segmentation = m;
        } else if (m == "empty") {
          run.segmentation = "none";
        } else {
          run.segmentation = options.model;
          run.precision = m == "int8" ? cnn::Precision::Int8 : cnn::Precision::Fp32;
        }
        announce("run", ran++, runs, runs_started, name + ", " + m);
        const DsslamRunSummary r =
            m == "empty"
                ? run_dsslam(*open_dataset(out.path() / "sequences" / (name + empty_suffix)), run,
                             out.path() / "runs" / name / m)
                : run_dsslam(*dataset, run, out.path() / "runs" / name / m);
        if (!r.evaluation) {
          throw Error(name + ": the synthetic sequence has no ground truth");
        }
        entries.push_back({s.name, m, seed, r.evaluation->ate, r.evaluation->rpe, r.frames,
                           r.tracked, r.lost, r.wall_s, r.median_share_of_keypoints_on_people,
                           r.mean_share_of_inliers_on_people, r.frames_resting_on_people});
      }
    }
  }
  util::write_text_atomic(out.path() / "tables.md", format_tables_markdown(entries));
  util::write_text_atomic(out.path() / "tables.json", tables_json(entries).dump(2) + "\n");
  util::write_file_atomic(out.path() / "ate_rmse.png", viz::encode_png(ate_bar_chart(entries)));
  out.commit();
  return entries;
}

std::vector<TableEntry> median_over_worlds(const std::vector<TableEntry>& entries) {
  const auto axes = sequences_and_methods(entries);
  std::vector<TableEntry> out;
  for (const std::string& sequence : axes.first) {
    for (const std::string& method : axes.second) {
      std::vector<const TableEntry*> worlds;
      for (const TableEntry& e : entries) {
        if (e.sequence == sequence && e.method == method) {
          worlds.push_back(&e);
        }
      }
      if (worlds.size() == 1) {  // one world: its entry as it is
        out.push_back(*worlds.front());
        continue;
      }
      if (worlds.empty()) {
        continue;
      }
      const auto median_of = [&](const auto& field) {
        std::vector<double> values;
        values.reserve(worlds.size());
        for (const TableEntry* e : worlds) {
          values.push_back(static_cast<double>(field(*e)));
        }
        return util::median(values);
      };
      const auto statistics = [&](const auto& which) {
        ErrorStatistics x;
        x.rmse_m = median_of([&](const TableEntry& e) { return which(e).rmse_m; });
        x.mean_m = median_of([&](const TableEntry& e) { return which(e).mean_m; });
        x.median_m = median_of([&](const TableEntry& e) { return which(e).median_m; });
        x.std_m = median_of([&](const TableEntry& e) { return which(e).std_m; });
        x.max_m = median_of([&](const TableEntry& e) { return which(e).max_m; });
        x.count = static_cast<std::size_t>(
            median_of([&](const TableEntry& e) { return which(e).count; }));
        return x;
      };
      TableEntry m;
      m.sequence = sequence;
      m.method = method;
      m.seed = 0;
      m.ate = statistics([](const TableEntry& e) -> const ErrorStatistics& { return e.ate; });
      m.rpe = statistics([](const TableEntry& e) -> const ErrorStatistics& { return e.rpe; });
      m.frames =
          static_cast<std::uint32_t>(median_of([](const TableEntry& e) { return e.frames; }));
      m.tracked =
          static_cast<std::uint32_t>(median_of([](const TableEntry& e) { return e.tracked; }));
      m.lost = static_cast<std::uint32_t>(median_of([](const TableEntry& e) { return e.lost; }));
      m.wall_s = median_of([](const TableEntry& e) { return e.wall_s; });
      m.keypoints_on_people = median_of([](const TableEntry& e) { return e.keypoints_on_people; });
      m.inliers_on_people = median_of([](const TableEntry& e) { return e.inliers_on_people; });
      m.frames_resting_on_people = static_cast<std::uint32_t>(
          median_of([](const TableEntry& e) { return e.frames_resting_on_people; }));
      out.push_back(m);
    }
  }
  return out;
}

std::string format_tables_markdown(const std::vector<TableEntry>& all_worlds) {
  const std::vector<TableEntry> entries = median_over_worlds(all_worlds);
  std::vector<std::uint32_t> seeds;
  for (const TableEntry& e : all_worlds) {
    if (std::find(seeds.begin(), seeds.end(), e.seed) == seeds.end()) {
      seeds.push_back(e.seed);
    }
  }
  const auto axes = sequences_and_methods(entries);
  const std::vector<std::string>& sequences = axes.first;
  const std::vector<std::string>& methods = axes.second;
  const auto find = [&](const std::string& s, const std::string& m) -> const TableEntry* {
    for (const TableEntry& e : entries) {
      if (e.sequence == s && e.method == m) {
        return &e;
      }
    }
    return nullptr;
  };
  std::ostringstream md;
  const auto table = [&](const char* title, bool ate) {
    md << "## " << title << "\n\nMetres. Methods: ";
    for (std::size_t k = 0; k < methods.size(); ++k) {
      const auto label = method_labels().find(methods[k]);
      md << (k ? "; " : "") << methods[k] << " = "
         << (label != method_labels().end() ? label->second : methods[k]);
    }
    md << ".\n\n| Sequence |";
    for (const std::string& m : methods) {
      md << " " << m << " RMSE | " << m << " mean | " << m << " median | " << m << " S.D. |";
    }
    md << "\n|---|";
    for (std::size_t k = 0; k < methods.size(); ++k) {
      md << "---:|---:|---:|---:|";
    }
    md << "\n";
    for (const std::string& s : sequences) {
      md << "| " << s << " |";
      for (const std::string& m : methods) {
        const TableEntry* e = find(s, m);
        if (!e) {
          md << " - | - | - | - |";
          continue;
        }
        const ErrorStatistics& x = ate ? e->ate : e->rpe;
        md << " " << number(x.rmse_m) << " | " << number(x.mean_m) << " | " << number(x.median_m)
           << " | " << number(x.std_m) << " |";
      }
      md << "\n";
    }
    md << "\n";
  };
  md << "# DS-SLAM on the synthetic world (the seed's Tables 4 and 5)\n\n";
  if (seeds.size() > 1) {
    md << "Each statistic is the median over " << seeds.size() << " worlds (seeds";
    for (std::size_t k = 0; k < seeds.size(); ++k) {
      md << (k ? ", " : " ") << seeds[k];
    }
    md << "); the ATE RMSE of each world follows the tables.\n\n";
  }
  table("Table 4: absolute trajectory error (ATE)", true);
  table("Table 5: translational relative pose error (RPE, frame to frame)", false);
  const bool several = seeds.size() > 1;
  // One world's entries of sequence s, and their ATE RMSE, by method.
  const auto world_entries = [&](const std::string& s, std::uint32_t seed) {
    std::map<std::string, const TableEntry*> by_method;
    for (const TableEntry& e : all_worlds) {
      if (e.sequence == s && e.seed == seed) {
        by_method[e.method] = &e;
      }
    }
    return by_method;
  };
  const auto rmse_of = [](const std::map<std::string, const TableEntry*>& by_method) {
    std::map<std::string, double> rmse;
    for (const auto& [method, e] : by_method) {
      rmse[method] = e->ate.rmse_m;
    }
    return rmse;
  };
  // The target for sequence s: on a walking sequence filtering cuts the ATE RMSE at least
  // 10-fold; where the people sit, it leaves it at most 10% worse.
  const auto sitting = [](const std::string& s) { return s.rfind("sitting", 0) == 0; };
  const auto meets_target = [&](const std::string& s, double none, double filtered) {
    return sitting(s) ? filtered <= 1.1 * none : none >= 10 * filtered;
  };
  // "k of n": the worlds of sequence s in which filtering with `method` meets the target, of those
  // that ran both; the median alone hides how the worlds split.
  const auto worlds_at_target = [&](const std::string& s, const std::string& method) {
    std::size_t ran = 0, met = 0;
    for (const std::uint32_t seed : seeds) {
      std::map<std::string, double> rmse = rmse_of(world_entries(s, seed));
      if (rmse.count("none") && rmse.count(method)) {
        ++ran;
        met += meets_target(s, rmse["none"], rmse[method]);
      }
    }
    return ran ? std::to_string(met) + " of " + std::to_string(ran) : std::string("-");
  };
  const bool empty_rooms = std::find(methods.begin(), methods.end(), "empty") != methods.end();
  md << "## Ratios\n\n"
     << (several ? "Of the medians over the worlds; then the number of worlds in which filtering "
                   "meets the target: on a walking sequence it cuts the ATE RMSE at least "
                   "10-fold (none / filtered >= 10), on sitting_static it makes it at most 10% "
                   "worse (filtered / none <= 1.1).\n\n"
                 : "")
     << (empty_rooms ? "none / empty is how many times the people multiply the error of the run "
                       "without filtering, against the same world without them. Filtering at "
                       "best brings a run back to about the empty world's error, so where this "
                       "ratio is under 10 a 10-fold cut is out of reach. Without their people "
                       "walking_static and sitting_static are one world (a static camera): a "
                       "table with both runs it once.\n\n"
                     : "")
     << "| Sequence | ATE RMSE none / oracle | none / fp32 | int8 / fp32 |"
     << (empty_rooms ? " none / empty |" : "")
     << (several ? " target | worlds at target, oracle | worlds at target, fp32 |" : "")
     << "\n|---|---:|---:|---:|" << (empty_rooms ? "---:|" : "")
     << (several ? "---|---:|---:|\n" : "\n");
  for (const std::string& s : sequences) {
    const TableEntry* none = find(s, "none");
    const TableEntry* oracle = find(s, "oracle");
    const TableEntry* fp32 = find(s, "fp32");
    const TableEntry* int8 = find(s, "int8");
    const auto ratio = [](const TableEntry* a, const TableEntry* b) {
      return a && b && b->ate.rmse_m > 0 ? number(a->ate.rmse_m / b->ate.rmse_m) : "-";
    };
    md << "| " << s << " | " << ratio(none, oracle) << " | " << ratio(none, fp32) << " | "
       << ratio(int8, fp32) << " |";
    if (empty_rooms) {
      md << " " << ratio(none, find(s, "empty")) << " |";
    }
    if (several) {
      md << " " << (sitting(s) ? "at most 10% worse" : "10x") << " | "
         << worlds_at_target(s, "oracle") << " | " << worlds_at_target(s, "fp32") << " |";
    }
    md << "\n";
  }
  if (several) {
    md << "\n## ATE RMSE per world\n\nMetres; then, by the world's person masks in the run "
          "without filtering, the median share of the keypoints that lie on people, the mean "
          "share of the tracking inliers that do, and the frames whose pose rests on people "
          "(more than a quarter of the inliers on them): what tells a world whose walkers drag "
          "the pose.\n\n| Sequence | seed |";
    for (const std::string& m : methods) {
      md << " " << m << " |";
    }
    md << " none / oracle | none / fp32 |" << (empty_rooms ? " none / empty |" : "")
       << " keypoints on people | inliers on people | frames resting on people |\n|---|---:|";
    for (std::size_t k = 0; k < methods.size(); ++k) {
      md << "---:|";
    }
    md << (empty_rooms ? "---:|" : "") << "---:|---:|---:|---:|---:|\n";
    for (const std::string& s : sequences) {
      for (const std::uint32_t seed : seeds) {
        const auto by_method = world_entries(s, seed);
        std::map<std::string, double> rmse = rmse_of(by_method);
        md << "| " << s << " | " << seed << " |";
        for (const std::string& m : methods) {
          md << " " << (rmse.count(m) ? number(rmse[m]) : "-") << " |";
        }
        const auto ratio = [&](const std::string& a, const std::string& b) {
          return rmse.count(a) && rmse.count(b) && rmse[b] > 0 ? number(rmse[a] / rmse[b]) : "-";
        };
        md << " " << ratio("none", "oracle") << " | " << ratio("none", "fp32") << " |";
        if (empty_rooms) {
          md << " " << ratio("none", "empty") << " |";
        }
        const auto none = by_method.find("none");
        if (none == by_method.end()) {
          md << " - | - | - |\n";
        } else {
          md << " " << percent(none->second->keypoints_on_people) << " | "
             << percent(none->second->inliers_on_people) << " | "
             << none->second->frames_resting_on_people << " |\n";
        }
      }
    }
  }
  return md.str();
}

nlohmann::json tables_json(const std::vector<TableEntry>& entries) {
  nlohmann::json list = nlohmann::json::array();
  for (const TableEntry& e : entries) {
    list.push_back({{"sequence", e.sequence},
                    {"method", e.method},
                    {"seed", e.seed},
                    {"ate", stats_json(e.ate)},
                    {"rpe", stats_json(e.rpe)},
                    {"frames", e.frames},
                    {"tracked", e.tracked},
                    {"lost", e.lost},
                    {"wall_s", e.wall_s},
                    {"people",
                     {{"keypoints_share", e.keypoints_on_people},
                      {"inliers_share", e.inliers_on_people},
                      {"frames_resting", e.frames_resting_on_people}}}});
  }
  return list;
}

cv::Mat ate_bar_chart(const std::vector<TableEntry>& all_worlds) {
  const std::vector<TableEntry> entries = median_over_worlds(all_worlds);
  const auto axes = sequences_and_methods(entries);
  const std::vector<std::string>& sequences = axes.first;
  const std::vector<std::string>& methods = axes.second;
  const int width = 1000, height = 420, left = 70, right = 20, top = 50, bottom = 70;
  cv::Mat chart(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  // log10 metres, whole decades around the data (at least one).
  double smallest = 1.0, largest = 1e-3;
  for (const TableEntry& e : all_worlds) {
    if (e.ate.rmse_m > 0) {
      smallest = std::min(smallest, e.ate.rmse_m);
      largest = std::max(largest, e.ate.rmse_m);
    }
  }
  const double lo = std::floor(std::log10(std::min(smallest, largest)));
  const double hi = std::max(lo + 1, std::ceil(std::log10(largest)));
  const auto y_of = [&](double metres) {
    const double l = std::clamp(std::log10(std::max(metres, 1e-6)), lo, hi);
    return static_cast<int>(height - bottom - (l - lo) / (hi - lo) * (height - top - bottom));
  };
  for (int e = static_cast<int>(lo); e <= static_cast<int>(hi); ++e) {
    const int y = y_of(std::pow(10.0, e));
    cv::line(chart, {left, y}, {width - right, y}, cv::Scalar(220, 220, 220), 1);
    char label[16];
    std::snprintf(label, sizeof(label), "1e%d m", e);
    cv::putText(chart, label, {5, y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(60, 60, 60));
  }
  const std::vector<cv::Scalar> colors{
      {60, 60, 220}, {60, 170, 60}, {200, 120, 40}, {40, 160, 220}, {150, 150, 150}};
  // Each method keeps its colour whichever of them ran.
  const auto color_of = [&](const std::string& method) {
    const auto& all = table_methods();
    const auto at = std::find(all.begin(), all.end(), method);
    return colors[static_cast<std::size_t>(at - all.begin()) % colors.size()];
  };
  const double group = static_cast<double>(width - left - right) /
                       static_cast<double>(std::max<std::size_t>(1, sequences.size()));
  const double bar = group * 0.8 / static_cast<double>(std::max<std::size_t>(1, methods.size()));
  for (std::size_t s = 0; s < sequences.size(); ++s) {
    const int x0 = left + static_cast<int>(s * group + group * 0.1);
    for (std::size_t m = 0; m < methods.size(); ++m) {
      for (const TableEntry& e : entries) {
        if (e.sequence != sequences[s] || e.method != methods[m]) {
          continue;
        }
        const int x = x0 + static_cast<int>(m * bar);
        const int y = y_of(e.ate.rmse_m);
        cv::rectangle(chart, cv::Point(x, y),
                      cv::Point(x + static_cast<int>(bar) - 2, height - bottom),
                      color_of(methods[m]), cv::FILLED);
        if (e.seed == 0) {  // a median over worlds: their range
          double low = e.ate.rmse_m, high = e.ate.rmse_m;
          for (const TableEntry& w : all_worlds) {
            if (w.sequence == e.sequence && w.method == e.method) {
              low = std::min(low, w.ate.rmse_m);
              high = std::max(high, w.ate.rmse_m);
            }
          }
          const int xc = x + static_cast<int>(bar) / 2 - 1;
          cv::line(chart, {xc, y_of(low)}, {xc, y_of(high)}, cv::Scalar(0, 0, 0), 1);
          cv::line(chart, {xc - 3, y_of(high)}, {xc + 3, y_of(high)}, cv::Scalar(0, 0, 0), 1);
        }
        // The value on a white ground, over the range line, so that the line does not cross it.
        char value[16];
        const double mm = e.ate.rmse_m * 1000.0;  // millimetres: short enough for narrow bars
        std::snprintf(value, sizeof(value), mm >= 1.0 ? "%.1f" : "%.2f", mm);
        int baseline = 0;
        const cv::Size text = cv::getTextSize(value, cv::FONT_HERSHEY_SIMPLEX, 0.3, 1, &baseline);
        cv::rectangle(chart, cv::Point(x - 1, y - 5 - text.height - 1),
                      cv::Point(x + text.width + 1, y - 5 + baseline), cv::Scalar(255, 255, 255),
                      cv::FILLED);
        cv::putText(chart, value, {x, y - 4}, cv::FONT_HERSHEY_SIMPLEX, 0.3,
                    cv::Scalar(40, 40, 40));
      }
    }
    cv::putText(chart, sequences[s], {x0, height - bottom + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.42,
                cv::Scalar(0, 0, 0));
  }
  for (std::size_t m = 0; m < methods.size(); ++m) {
    const int x = left + static_cast<int>(m) * 200;
    cv::rectangle(chart, {x, height - 28}, {x + 14, height - 14}, color_of(methods[m]), cv::FILLED);
    cv::putText(chart, methods[m], {x + 20, height - 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0));
  }
  const bool over_worlds = entries.size() < all_worlds.size();
  cv::putText(chart,
              over_worlds ? "ATE RMSE (log scale, values in mm): median over the worlds, line: "
                            "their range"
                          : "ATE RMSE (log scale, values in mm): synthetic fr3-like sequences",
              {left, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0));
  return chart;
}

}  // namespace vkslam::slam::dsslam
