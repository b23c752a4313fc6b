#pragma once
// Shared pieces of the command-line program: the error type that maps to exit code 2, and
// quantity options parsed with their units.
#include <stdexcept>
#include <string>

#include <boost/program_options.hpp>

#include "wetgrain/io/scene_file.hpp"
#include "wetgrain/model/materials.hpp"
#include "wetgrain/physics/units.hpp"

namespace wetgrain::app {

// A usage error: printed as one line "wetgrain <command>: <message>" and exit code 2.
class CliError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The value of option --name parsed as a quantity of `dimension`; CliError naming the option.
double quantity_option(const boost::program_options::variables_map& vm, const std::string& name,
                       units::Dimension dimension);
// The value of option `name` as an error message shows it: a string option as given ("2kPa"), a
// number in its shortest form ("0.5", "1e-05"; std::to_string would print "0.500000").
std::string option_text(const boost::program_options::variables_map& vm, const std::string& name);

// Parses argv into vm; unknown options and malformed ones become CliError. Negative numbers
// ("--gap -0.2um") read as values: there are no short options. With --help (which `options`
// must declare) it prints the options and returns false: the command then returns 0.
bool parse_options(int argc, char** argv, const boost::program_options::options_description& options,
                   boost::program_options::variables_map& vm,
                   const boost::program_options::positional_options_description* positional = nullptr);

int bench_command(int argc, char** argv);
int bridge_command(int argc, char** argv);
int bridge_table_command(int argc, char** argv);
int generate_sample_command(int argc, char** argv);
int run_command(int argc, char** argv);

}  // namespace wetgrain::app
