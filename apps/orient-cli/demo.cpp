// orient-cli demo: the main job on an embedded default. It renders a walking scene with the
// simulator, reads the dataset back through the DepthSource, summarises it and writes a contact
// sheet. (The pipeline stages join this command as they land: detection, orientation, fusion.)

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <fmt/format.h>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "commands.hpp"
#include "orient/depth_source.hpp"
#include "orient/draw.hpp"
#include "orient/error.hpp"
#include "orient/labels.hpp"
#include "orient/sim/scenario.hpp"

namespace orient::cli {

void register_demo(CLI::App& app, const GlobalOptions& g) {
  struct Options {
    std::string out = "demo-out";
    int frames = 150;
    std::uint64_t seed = 1;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("demo", "Render a walking scene, read it back and summarise it");
  cmd->add_option("--out", o->out, "Folder for the dataset and pictures (replaced)")->capture_default_str();
  cmd->add_option("--frames", o->frames, "Frames to render")->check(CLI::Range(2, 100000))->capture_default_str();
  cmd->add_option("--seed", o->seed, "Random seed")->capture_default_str();
  cmd->callback([o, &g] {
    namespace fs = std::filesystem;
    const fs::path dataset = fs::path(o->out) / "walk-square";
    sim::ScenarioParams sp;
    sp.name = "walk-square";
    sp.seed = o->seed;
    sp.frames = o->frames;
    sp.colour = true;
    sim::SynthOptions so;
    so.overwrite = true;
    std::optional<Progress> bar;
    so.progress = [&](std::size_t done, std::size_t total) {
      if (!bar) bar.emplace("demo: render", total, g);
      bar->update(done);
    };
    sim::synthesize(sp, dataset.string(), so);
    if (bar) bar->finish();

    auto source = open_depth_source(dataset.string(), true);
    const auto labels = read_labels(source->info().labels_path);
    Progress reading("demo: read back", source->size(), g);
    std::vector<cv::Mat> tiles;
    std::size_t persons = 0, valid = 0, pixels = 0;
    double nearest = 1e9, farthest = 0.0;
    DepthFrame f;
    while (source->read(f)) {
      const cv::Mat m = f.metres();
      valid += static_cast<std::size_t>(cv::countNonZero(m));
      pixels += m.total();
      const auto it = labels.find(f.number);
      if (it != labels.end()) {
        for (const PersonLabel& p : it->second.persons) {
          ++persons;
          if (p.position_m) {
            nearest = std::min(nearest, p.position_m->y());
            farthest = std::max(farthest, p.position_m->y());
          }
        }
      }
      if (tiles.size() < 8 && f.number % std::max<std::int64_t>(1, o->frames / 8) == 0) {
        cv::Mat d = colourize_depth(f.depth, f.depth_scale);
        if (it != labels.end())
          for (const PersonLabel& p : it->second.persons)
            if (p.bbox) draw_person(d, *p.bbox, std::to_string(p.id), p.orientation_deg, {255, 255, 255});
        tiles.push_back(d);
      }
      reading.tick();
    }
    reading.finish();
    const fs::path sheet = fs::path(o->out) / "preview.png";
    if (!cv::imwrite(sheet.string(), contact_sheet(tiles, 4, 320)))
      throw BadInput(sheet.string(), "cannot write the PNG");
    const Camera& cam = source->camera();
    std::cout << fmt::format(
        "demo: {} frames of {}x{} ({:.1f} % valid depth), camera {:.2f} m high, pitch {:.1f} deg\n"
        "demo: {} labelled person-frames walking the 000 square, {:.2f} to {:.2f} m ahead\n"
        "demo: dataset {}\ndemo: contact sheet {}\n",
        source->size(), cam.pinhole.width, cam.pinhole.height,
        pixels ? 100.0 * valid / pixels : 0.0, cam.ground.height_m, cam.ground.pitch_deg, persons,
        nearest, farthest, dataset.string(), sheet.string());
  });
}

}  // namespace orient::cli
