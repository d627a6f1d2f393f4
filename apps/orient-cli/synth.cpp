// orient-cli synth: renders a named simulated scenario into dataset folder(s).

#include <CLI/CLI.hpp>
#include <iostream>

#include "commands.hpp"
#include "orient/sim/scenario.hpp"

namespace orient::cli {

void register_synth(CLI::App& app, const GlobalOptions& g) {
  struct Options {
    sim::ScenarioParams scenario;
    std::string sensor;
    std::string out;
    sim::SynthOptions synth;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand("synth", "Render a simulated, labelled dataset folder");
  cmd->add_option("--scenario", o->scenario.name, "What to render")
      ->required()
      ->check(CLI::IsMember(sim::scenario_names()));
  cmd->add_option("--out", o->out, "Output folder (refused when it exists and is not empty)")
      ->required();
  cmd->add_option("--seed", o->scenario.seed, "Random seed; the same seed gives the same data")
      ->capture_default_str();
  cmd->add_option("--frames", o->scenario.frames, "Frames to render (0 = the scenario's own length)")
      ->check(CLI::Range(0, 10000000))
      ->capture_default_str();
  cmd->add_option("--sensor", o->sensor,
                  "Depth sensor model (default kinect1; train: kinect1/tof/stereo by shard)")
      ->check(CLI::IsMember({"ideal", "kinect1", "tof", "stereo"}));
  cmd->add_flag("--still-camera", o->scenario.still_camera,
                "moving-camera: keep the camera at its first pose (the same people, a still camera)");
  cmd->add_flag("--rgb", o->scenario.colour, "Also write the registered colour frames to rgb/");
  cmd->add_option("--views", o->scenario.views, "Calibrated cameras around one scene (view-K/)")
      ->check(CLI::Range(1, 16))
      ->capture_default_str();
  cmd->add_option("--threads", o->synth.threads, "Rendering threads (output does not depend on it)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->add_option("--shard-frames", o->synth.shard_frames, "train: frames per shard folder")
      ->check(CLI::Range(1, 10000000))
      ->capture_default_str();
  cmd->add_flag("--force", o->synth.overwrite, "Write into a non-empty output folder");
  cmd->callback([o, &g] {
    if (!o->sensor.empty()) o->scenario.sensor = sim::parse_sensor_kind(o->sensor);
    sim::SynthOptions synth = o->synth;
    std::optional<Progress> bar;
    synth.progress = [&](std::size_t done, std::size_t total) {
      if (!bar) bar.emplace("synth " + o->scenario.name, total, g);
      bar->update(done);
    };
    const auto dirs = sim::synthesize(o->scenario, o->out, synth);
    if (bar) bar->finish();
    for (const auto& d : dirs) std::cout << d << "\n";
  });
}

}  // namespace orient::cli
