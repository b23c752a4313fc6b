#include "cli.hpp"

#include <iostream>

namespace po = boost::program_options;

namespace wetgrain::app {

double quantity_option(const po::variables_map& vm, const std::string& name,
                       units::Dimension dimension) {
  const std::string text = vm[name].as<std::string>();
  try {
    return units::parse_quantity(text, dimension);
  } catch (const units::UnitError& e) {
    throw CliError("--" + name + ": " + e.what());
  }
}

bool parse_options(int argc, char** argv, const po::options_description& options,
                   po::variables_map& vm, const po::positional_options_description* positional) {
  try {
    po::command_line_parser parser(argc, argv);
    parser.options(options).style(po::command_line_style::unix_style ^ po::command_line_style::allow_short);
    if (positional) parser.positional(*positional);
    po::store(parser.run(), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    throw CliError(e.what());
  }
  if (vm.count("help")) {
    std::cout << options << "\n";
    return false;
  }
  return true;
}

}  // namespace wetgrain::app
