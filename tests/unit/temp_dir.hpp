#pragma once
// Scratch directories of the unit tests: each a fresh /tmp/wetgrain-NAME-XXXXXX (mkdtemp, so
// concurrent test processes cannot collide), removed with everything in it when the test program
// exits, pass or fail. Set WETGRAIN_KEEP_TEST_DIRS=1 to keep them for a look; each is then printed
// to stderr as it is made.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <string>
#include <system_error>
#include <vector>

namespace wetgrain::testing {

namespace detail {
class TempDirRegistry {
 public:
  static TempDirRegistry& instance() {
    static TempDirRegistry registry;
    return registry;
  }
  void add(const std::string& path) {
    const std::lock_guard<std::mutex> lock(mutex_);
    paths_.push_back(path);
  }
  bool keep() const { return std::getenv("WETGRAIN_KEEP_TEST_DIRS") != nullptr; }
  ~TempDirRegistry() {
    if (keep()) return;
    for (const std::string& path : paths_) {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  }

 private:
  std::mutex mutex_;
  std::vector<std::string> paths_;
};
}  // namespace detail

inline std::string temp_dir(const std::string& name) {
  detail::TempDirRegistry& registry = detail::TempDirRegistry::instance();
  std::string pattern = "/tmp/wetgrain-" + name + "-XXXXXX";
  REQUIRE(::mkdtemp(pattern.data()) != nullptr);
  registry.add(pattern);
  if (registry.keep()) std::cerr << "test directory kept: " << pattern << "\n";
  return pattern;
}

}  // namespace wetgrain::testing
