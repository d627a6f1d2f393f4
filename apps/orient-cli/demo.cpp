// orient-cli demo: the main job on an embedded default. It renders a walking scene with the
// simulator (Kinect v1 depth and colour), runs the whole pipeline over it as `run` would,
// scores it against the scene's ground truth as `eval` does, and writes overlays, a contact
// sheet and the plots.

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "commands.hpp"
#include "detect_run.hpp"
#include "eval_common.hpp"
#include "orient/draw.hpp"
#include "orient/error.hpp"
#include "orient/sim/scenario.hpp"

namespace orient::cli {

void register_demo(CLI::App& app, const GlobalOptions& g) {
  struct Options {
    std::string out = "demo-out";
    int frames = 300;
    std::uint64_t seed = 1;
    PipelineOptions pipeline;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "demo", "Render a walking scene, run the whole pipeline on it and score it");
  cmd->add_option("--out", o->out, "Folder for the dataset and pictures (replaced)")
      ->capture_default_str();
  cmd->add_option("--frames", o->frames, "Frames to render")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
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

    const fs::path overlays = fs::path(o->out) / "overlay";
    const fs::path results = fs::path(o->out) / "results.jsonl";
    ResultWriter writer(results.string());
    std::vector<cv::Mat> tiles;
    std::vector<std::string> captions;
    const std::int64_t every = std::max(1, o->frames / 12);
    const EvalReport r = evaluate_folder(
        dataset.string(), o->pipeline, o->out, g,
        [&](const DepthFrame& frame, const PipelineStep& step, const FrameLabel* label) {
          writer.write(step.result);
          write_overlay(overlays.string(), frame, step.result);
          if (frame.number % every != 0 || tiles.size() >= 12) return;
          cv::Mat image = overlay_image(frame, step.result);
          std::string caption = fmt::format("frame {}", frame.number);
          if (label && !label->persons.empty() && label->persons[0].orientation_deg)
            caption += fmt::format(", truth {:.0f} deg", *label->persons[0].orientation_deg);
          if (!step.result.persons.empty() && step.result.persons[0].orientation_deg)
            caption += fmt::format(", orient {:.0f} deg", *step.result.persons[0].orientation_deg);
          tiles.push_back(image);
          captions.push_back(caption);
        });
    const fs::path sheet = fs::path(o->out) / "overlays.png";
    if (!cv::imwrite(sheet.string(), contact_sheet(tiles, 4, 320, captions)))
      throw BadInput(sheet.string(), "cannot write the PNG");
    std::cout << "demo: " << o->frames << " frames of the 000 square walk rendered to "
              << dataset.string() << "\n";
    print_report(r, o->pipeline);
    std::cout << "wrote:           " << results.string() << " (run output)\n"
              << "wrote:           " << overlays.string() << "/ (one PNG per frame)\n"
              << "wrote:           " << sheet.string() << "\n";
  });
}

}  // namespace orient::cli
