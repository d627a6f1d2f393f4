#pragma once
// orient-cli's commands: each register_<name>() adds one subcommand to the app, with its options
// and a callback that does the work (see main.cpp). A command reports failure by throwing
// orient::BadInput / orient::InvalidParams; cli_common's run() turns that into the exit code.

#include "cli_common.hpp"

namespace orient::cli {

/// `orient-cli info DIR [--json]`: opens a dataset folder or TUM RGB-D sequence, reads and
/// validates every frame and the whole labels.jsonl, and prints a summary to stdout.
void register_info(CLI::App& app, const GlobalOptions& g);

/// `orient-cli synth --scenario NAME --out DIR [...]`: renders a simulated dataset (orient::sim).
void register_synth(CLI::App& app, const GlobalOptions& g);

/// `orient-cli preview DIR [--out FILE]`: a contact sheet PNG of depth (and colour) frames with
/// their labelled boxes and orientations.
void register_preview(CLI::App& app, const GlobalOptions& g);

/// `orient-cli demo [--out DIR]`: the main job on an embedded default scene (see demo.cpp).
void register_demo(CLI::App& app, const GlobalOptions& g);

/// `orient-cli train-detector DATA... --out MODEL`: trains the depth upper-body detector on
/// labelled dataset folders (a folder of shard-NNN dataset folders is expanded).
void register_train_detector(CLI::App& app, const GlobalOptions& g);

/// `orient-cli train-orientation DATA... --out MODEL [--method hog] [--max-samples N]`: trains
/// an orientation regressor on the labelled people 1.0-4.5 m away in dataset folders.
void register_train_orientation(CLI::App& app, const GlobalOptions& g);

/// `orient-cli detect DIR [--out FILE]`: detector, box tracker and positions over a folder,
/// written as run output JSON Lines (docs/formats.md).
void register_detect(CLI::App& app, const GlobalOptions& g);

/// `orient-cli eval-detect DIR [--json] [--peer-opencv]`: the same scored against labels.jsonl.
void register_eval_detect(CLI::App& app, const GlobalOptions& g);

/// `orient-cli run DIR [--out FILE] [--overlay DIR] [--video FILE] [--threads N]`: the whole
/// pipeline (detect.cpp).
void register_run(CLI::App& app, const GlobalOptions& g);

/// `orient-cli eval DIR [--json] [--plots DIR]`: the whole pipeline scored against labels.jsonl.
void register_eval(CLI::App& app, const GlobalOptions& g);

/// `orient-cli bench DIR [--json] [--repeat N]`: per-stage median and p99 times, fps and memory.
void register_bench(CLI::App& app, const GlobalOptions& g);

}  // namespace orient::cli
