// orient-cli: the command-line front end of orient. Each command lives in its own file and is
// registered here; cli_common maps failures to exit codes (0 ok, 1 internal, 2 usage, 3 input).

#include <CLI/CLI.hpp>
#include <iostream>

#include "cli_common.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Where the people around a robot are and which way they face, from depth cameras.",
               "orient-cli"};
  orient::cli::GlobalOptions g;
  orient::cli::add_global_options(app, g);
  orient::cli::register_info(app, g);
  orient::cli::register_synth(app, g);
  orient::cli::register_preview(app, g);
  orient::cli::register_demo(app, g);
  orient::cli::register_train_detector(app, g);
  orient::cli::register_train_orientation(app, g);
  orient::cli::register_detect(app, g);
  orient::cli::register_eval_detect(app, g);
  orient::cli::register_run(app, g);
  orient::cli::register_eval(app, g);
  orient::cli::register_bench(app, g);
  return orient::cli::run(app, argc, argv, std::cout, std::cerr);
}
