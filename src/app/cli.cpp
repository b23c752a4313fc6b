#include "cli.hpp"

#include <iostream>
#include <sstream>
#include <string>
#include <vector>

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

std::string option_text(const po::variables_map& vm, const std::string& name) {
  const boost::any& value = vm[name].value();
  if (const auto* text = boost::any_cast<std::string>(&value)) return *text;
  std::ostringstream out;
  if (const auto* d = boost::any_cast<double>(&value)) {
    out << *d;
  } else if (const auto* i = boost::any_cast<int>(&value)) {
    out << *i;
  } else {
    out << "(a value)";
  }
  return out.str();
}

bool parse_options(int argc, char** argv, const po::options_description& options,
                   po::variables_map& vm, const po::positional_options_description* positional) {
  // Without a positional description Boost ignores stray words ("bridge junk --r1 ..."); an
  // empty one makes every word an error, reported below with the word itself.
  const po::positional_options_description none;
  const po::positional_options_description& words = positional ? *positional : none;
  const auto style = po::command_line_style::unix_style ^ po::command_line_style::allow_short;
  for (int k = 1; k < argc; ++k) {
    const std::string arg = argv[k];
    std::string shown;
    bool control = false;
    for (unsigned char ch : arg) {
      control = control || ch < 0x20 || ch == 0x7f;
      shown += ch < 0x20 || ch == 0x7f ? '?' : static_cast<char>(ch);
    }
    if (control) {
      throw CliError("argument '" + shown + "' holds a control character (shown as ?); expected plain text");
    }
  }
  try {
    po::command_line_parser parser(argc, argv);
    parser.options(options).style(style).positional(words);
    po::store(parser.run(), vm);
    po::notify(vm);
  } catch (const po::too_many_positional_options_error&) {
    std::string stray;
    try {
      po::command_line_parser again(argc, argv);
      const po::parsed_options all = again.options(options).style(style).allow_unregistered().run();
      const std::vector<std::string> free_words = po::collect_unrecognized(all.options, po::include_positional);
      const unsigned allowed = words.max_total_count();
      if (free_words.size() > allowed) stray = free_words[allowed];
    } catch (const po::error&) {
    }
    throw CliError("unexpected argument '" + stray + "'" +
                   (positional ? std::string("; expected only ") + std::to_string(words.max_total_count()) +
                                     " positional argument(s) and --options"
                               : std::string("; this command takes only --options")));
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
