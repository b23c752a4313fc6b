// `wetgrain run SCENE.ini`: runs one experiment (a scene file) and writes its outputs. The run
// itself is the library's (wetgrain/run/run_scene.hpp); this is its command line.
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "wetgrain/run/run_scene.hpp"

namespace po = boost::program_options;

namespace wetgrain::app {

int run_command(int argc, char** argv) {
  po::options_description options(
      "wetgrain run SCENE.ini: runs one experiment. Options");
  options.add_options()
      ("scene", po::value<std::string>(), "the scene file (positional)")
      ("set", po::value<std::vector<std::string>>()->composing(), "override a key: --set key=value (repeatable)")
      ("out", po::value<std::string>(), "output directory (default: out/<scene name>); refused if it holds an earlier run")
      ("overwrite", "replace the earlier run in --out: its files (and nothing else) are removed first")
      ("resume", po::value<std::string>(), "continue the interrupted run in DIR from its checkpoint (no scene, --set or --out)")
      ("help-keys", "print every scene key, its unit, default and meaning (Markdown)")
      ("print-layout", "print the implicit integrator's state layout (every entry, unit, tolerance) and stop")
      ("quiet", "no progress line")
      ("help", "this help");
  po::positional_options_description positional;
  positional.add("scene", 1);
  po::variables_map vm;
  if (!parse_options(argc, argv, options, vm, &positional)) return 0;
  if (vm.count("help-keys")) {
    std::cout << scene_keys_help();
    return 0;
  }
  run::RunRequest request;
  if (vm.count("resume")) {
    // --resume DIR: the scene, its overrides and the output directory are the checkpoint's.
    for (const char* other : {"scene", "set", "out", "overwrite", "print-layout"}) {
      if (vm.count(other)) {
        throw CliError(std::string("--resume: ") + (std::string(other) == "scene" ? "a scene file" : std::string("--") + other) +
                       " given too; expected --resume DIR alone (the scene and its settings are the checkpoint's)");
      }
    }
    request.resume_dir = vm["resume"].as<std::string>();
    if (request.resume_dir.empty()) {
      throw CliError("--resume '': an empty directory name; expected the directory of an interrupted run");
    }
  } else {
    if (!vm.count("scene")) throw CliError("give a scene file: wetgrain run SCENE.ini");
    request.scene_path = vm["scene"].as<std::string>();
    if (vm.count("set")) request.overrides = vm["set"].as<std::vector<std::string>>();
    if (vm.count("out")) request.out_dir = vm["out"].as<std::string>();
  }
  request.overwrite = vm.count("overwrite") > 0;
  request.print_layout = vm.count("print-layout") > 0;
  request.quiet = vm.count("quiet") > 0;
  request.program = std::string("wetgrain ") + WETGRAIN_VERSION;
  for (int k = 0; k < argc; ++k) request.command.push_back(argv[k]);
  request.catch_signals = true;
  run::RunResult result;
  try {
    result = run::run_scene(request);
  } catch (const run::RunInputError& e) {
    throw CliError(e.what());
  }
  switch (result.status) {
    case run::RunResult::Status::layout_only:
      std::cout << result.layout;
      return 0;
    case run::RunResult::Status::interrupted:
      return result.exit_code;
    case run::RunResult::Status::complete:
      break;
  }
  const run::RunStats& s = result.stats;
  std::printf("wetgrain run: %s -> %s: %s, %ld steps, %.1f s wall, final porosity %.5f\n", result.scene_path.c_str(),
              result.out_dir.c_str(), s.integrator.c_str(), s.steps, s.wall_seconds, s.final_porosity);
  return 0;
}

}  // namespace wetgrain::app
