// wetgrain: the command-line program. One sub-command per task; usage errors exit with code 2.
#include <cstring>
#include <exception>
#include <iostream>
#include <string>

#include "cli.hpp"

namespace {

void print_usage(std::ostream& out) {
  out << "wetgrain - discrete model of unsaturated granular soils (Gili & Alonso 2002)\n\n"
         "usage: wetgrain <command> [options]\n\n"
         "commands:\n"
         "  run           run a scene file (an experiment): wetgrain run SCENE.ini [--set k=v] [--out DIR [--overwrite]],\n"
         "                or continue an interrupted one: wetgrain run --resume DIR\n"
         "  bridge        one capillary bridge between two spheres: volume, suction, force, ...\n"
         "  bridge-table  a sweep of bridges as CSV (toroidal and Young-Laplace side by side)\n"
         "  generate-sample  a point-A sample file (random placement, compaction at p and s)\n"
         "  bench         speed against accuracy: work-precision, stability, scaling, make-sample\n\n"
         "'wetgrain <command> --help' describes a command's options.\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc >= 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    print_usage(std::cout);
    return 0;
  }
  // Usage errors are one line (the commands are listed by --help).
  static const char* const commands = "run, bridge, bridge-table, generate-sample, bench";
  if (argc < 2) {
    std::cerr << "wetgrain: give a command: one of " << commands << " ('wetgrain --help' describes them)\n";
    return 2;
  }
  const std::string command = argv[1];
  try {
    if (command == "bridge") return wetgrain::app::bridge_command(argc - 1, argv + 1);
    if (command == "bridge-table") return wetgrain::app::bridge_table_command(argc - 1, argv + 1);
    if (command == "run") return wetgrain::app::run_command(argc - 1, argv + 1);
    if (command == "bench") return wetgrain::app::bench_command(argc - 1, argv + 1);
    if (command == "generate-sample") return wetgrain::app::generate_sample_command(argc - 1, argv + 1);
    std::cerr << "wetgrain: unknown command '" << command << "'; expected one of " << commands
              << " ('wetgrain --help' describes them)\n";
    return 2;
  } catch (const wetgrain::app::CliError& e) {
    std::cerr << "wetgrain " << command << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "wetgrain " << command << ": error: " << e.what() << "\n";
    return 1;
  }
}
