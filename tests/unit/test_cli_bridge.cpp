// `wetgrain bridge` from the outside: the acceptance numbers, JSON keys, and every
// bad-input case of the command (one line on stderr naming the argument, exit code 2).
#include <catch2/catch.hpp>

#include <array>
#include <cstdio>
#include <regex>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>

namespace {

struct Result {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

Result run(const std::string& args) {
  char err_template[] = "/tmp/wetgrain-cli-XXXXXX";
  const int fd = mkstemp(err_template);
  REQUIRE(fd >= 0);
  close(fd);
  const std::string err_file = err_template;
  const std::string command = std::string(WETGRAIN_BINARY) + " " + args + " 2>" + err_file;
  Result r;
  FILE* pipe = popen(command.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe)) r.out += buffer.data();
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (FILE* f = std::fopen(err_file.c_str(), "r")) {
    while (std::fgets(buffer.data(), buffer.size(), f)) r.err += buffer.data();
    std::fclose(f);
  }
  std::remove(err_file.c_str());
  return r;
}

double json_number(const std::string& json, const std::string& key) {
  const std::regex pattern("\"" + key + "\": (-?[0-9.eE+-]+)");
  std::smatch m;
  REQUIRE(std::regex_search(json, m, pattern));
  return std::stod(m[1].str());
}

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace

TEST_CASE("bridge --json: the issue's acceptance point (capillary_bridge.md scales)", "[cli][bridge]") {
  const Result r = run("bridge --r1 20um --r2 20um --gap 0 --suction 90kPa --json");
  REQUIRE(r.exit_code == 0);
  CHECK(lines(r.out) == 1);
  CHECK(json_number(r.out, "force") == Approx(8.1e-6).epsilon(0.02));
  CHECK(json_number(r.out, "psi1") == Approx(0.26).epsilon(0.05));
  CHECK(json_number(r.out, "suction") == Approx(90e3).epsilon(1e-12));
  for (const char* key : {"volume", "psi2", "neck_radius", "interface_area", "rupture_distance"}) {
    CHECK(json_number(r.out, key) > 0.0);
  }
}

TEST_CASE("bridge: volume given inverts suction given, units agree", "[cli][bridge]") {
  const Result a = run("bridge --r1 15um --r2 25um --gap 0.1um --suction 30kPa --json");
  REQUIRE(a.exit_code == 0);
  const double v = json_number(a.out, "volume");
  char args[256];
  std::snprintf(args, sizeof args, "bridge --r1 1.5e-5 --r2 0.025mm --gap 1e-7 --volume %.17gm3 --json", v);
  const Result b = run(args);
  REQUIRE(b.exit_code == 0);
  CHECK(json_number(b.out, "suction") == Approx(30e3).epsilon(1e-10));
  CHECK(json_number(b.out, "force") == Approx(json_number(a.out, "force")).epsilon(1e-10));
  // Human-readable output names the quantities with units.
  const Result text = run("bridge --r1 20um --r2 20um --suction 90kPa");
  REQUIRE(text.exit_code == 0);
  CHECK(text.out.find("uN") != std::string::npos);
  CHECK(text.out.find("rupture distance") != std::string::npos);
}

TEST_CASE("bridge --model young-laplace agrees with toroidal at high suction", "[cli][bridge]") {
  const Result t = run("bridge --r1 20um --r2 20um --suction 300kPa --json");
  const Result y = run("bridge --r1 20um --r2 20um --suction 300kPa --model young-laplace --json");
  REQUIRE(t.exit_code == 0);
  REQUIRE(y.exit_code == 0);
  // Small filling angle: the toroidal force is within a few per cent of the exact one.
  CHECK(json_number(t.out, "force") == Approx(json_number(y.out, "force")).epsilon(0.03));
}

TEST_CASE("bridge: bad input is one line naming the argument, exit code 2", "[cli][bridge]") {
  struct Case {
    const char* args;
    const char* must_name;
  };
  const Case cases[] = {
      {"bridge --r1 -20um --r2 20um --suction 90kPa", "--r1"},
      {"bridge --r1 20um --r2 0 --suction 90kPa", "--r2"},
      {"bridge --r1 20furlong --r2 20um --suction 90kPa", "--r1"},
      {"bridge --r1 20um --r2 20um --suction 90kPsi", "--suction"},
      {"bridge --r1 20um --r2 20um --suction 90um", "--suction"},
      {"bridge --r1 20um --r2 20um --suction 90kPa --volume 1e-17m3", "--suction"},
      {"bridge --r1 20um --r2 20um", "--suction"},
      {"bridge --r1 20um --r2 20um --gap 5um --suction 90kPa", "--suction"},
      {"bridge --r1 20um --r2 20um --gap 50um --volume 1e-17m3", "--volume"},
      {"bridge --r1 20um --r2 20um --volume -1e-17m3", "--volume"},
      {"bridge --r1 20um --r2 20um --suction 90kPa --contact-angle 100deg", "--contact-angle"},
      {"bridge --r1 20um --r2 20um --suction 90kPa --model spline", "--model"},
      {"bridge --r2 20um --suction 90kPa", "--r1"},
      {"bridge --r1 20um --r2 20um --suction 90kPa --colour blue", "colour"},
      {"bridge --r1 abc --r2 20um --suction 90kPa", "--r1"},
  };
  for (const Case& c : cases) {
    INFO(c.args);
    const Result r = run(c.args);
    CHECK(r.exit_code == 2);
    CHECK(r.out.empty());
    CHECK(lines(r.err) == 1);
    CHECK(r.err.find(c.must_name) != std::string::npos);
    CHECK(r.err.find("nan") == std::string::npos);
  }
}
