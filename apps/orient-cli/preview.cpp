// orient-cli preview: a contact sheet of a dataset's depth (and colour) frames with its labels.

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <map>
#include <opencv2/imgcodecs.hpp>

#include "commands.hpp"
#include "orient/depth_source.hpp"
#include "orient/draw.hpp"
#include "orient/error.hpp"
#include "orient/labels.hpp"

namespace orient::cli {

void register_preview(CLI::App& app, const GlobalOptions& g) {
  struct Options {
    std::string dir;
    std::string out;
    int tiles = 12;
    int columns = 4;
    int tile_width = 320;
    double far_m = 6.0;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("preview", "Write a contact sheet PNG of a dataset's frames");
  cmd->add_option("DIR", o->dir, "Dataset folder (orient or TUM RGB-D)")->required();
  cmd->add_option("--out", o->out, "PNG to write (default DIR/preview.png)");
  cmd->add_option("--tiles", o->tiles, "Frames shown, evenly spread")
      ->check(CLI::Range(1, 400))
      ->capture_default_str();
  cmd->add_option("--columns", o->columns, "Tiles per row")->check(CLI::Range(1, 40))->capture_default_str();
  cmd->add_option("--tile-width", o->tile_width, "Pixels")->check(CLI::Range(16, 2000))->capture_default_str();
  cmd->add_option("--far", o->far_m, "Depth shown as the farthest colour, metres")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->callback([o, &g] {
    auto source = open_depth_source(o->dir, true);
    const DepthSourceInfo& info = source->info();
    std::map<std::int64_t, FrameLabel> labels;
    if (!info.labels_path.empty()) labels = read_labels(info.labels_path);
    const std::size_t n = source->size();
    const std::size_t shown = std::min<std::size_t>(n, static_cast<std::size_t>(o->tiles));
    std::vector<cv::Mat> tiles;
    std::vector<std::string> captions;
    Progress progress("preview", shown, g);
    for (std::size_t k = 0; k < shown; ++k) {
      source->seek(shown > 1 ? k * (n - 1) / (shown - 1) : 0);
      DepthFrame f;
      if (!source->read(f)) break;
      cv::Mat depth = colourize_depth(f.depth, f.depth_scale, 0.5, o->far_m);
      cv::Mat colour = f.colour.empty() ? cv::Mat() : f.colour.clone();
      std::string caption = "frame " + std::to_string(f.number);
      if (auto it = labels.find(f.number); it != labels.end()) {
        for (const PersonLabel& p : it->second.persons) {
          if (!p.bbox) continue;
          const std::string text = p.orientation_deg
                                       ? std::to_string(p.id) + ": " +
                                             std::to_string(static_cast<int>(*p.orientation_deg))
                                       : std::to_string(p.id);
          draw_person(depth, *p.bbox, text, p.orientation_deg, {255, 255, 255});
          if (!colour.empty()) draw_person(colour, *p.bbox, text, p.orientation_deg, {0, 255, 0});
        }
        if (it->second.persons.empty()) caption += " (nobody)";
      }
      tiles.push_back(depth);
      captions.push_back(caption);
      if (!colour.empty()) {
        tiles.push_back(colour);
        captions.emplace_back("colour");
      }
      progress.tick();
    }
    progress.finish();
    const int columns = info.has_colour ? 2 * ((o->columns + 1) / 2) : o->columns;
    const cv::Mat sheet = contact_sheet(tiles, columns, o->tile_width, captions);
    const std::string out =
        o->out.empty() ? (std::filesystem::path(o->dir) / "preview.png").string() : o->out;
    if (sheet.empty() || !cv::imwrite(out, sheet)) throw BadInput(out, "cannot write the PNG");
    std::cout << out << "\n";
  });
}

}  // namespace orient::cli
