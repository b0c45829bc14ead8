#pragma once
// Outputs: files written to temporary names in one directory and renamed into place together by commit(),
// so that a command that fails leaves no partial output behind (the temporaries are removed).

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace swarmgrid::app {

// Writes the outputs to temporary names, then renames them into place together.
class Outputs {
 public:
  explicit Outputs(const std::string& dir) : dir_(dir) {}
  std::ofstream open(const std::string& name) {
    std::filesystem::create_directories(dir_);
    const std::filesystem::path tmp = std::filesystem::path(dir_) / ("." + name + ".partial");
    staged_.emplace_back(tmp, std::filesystem::path(dir_) / name);
    std::ofstream f(tmp);
    if (!f) throw std::runtime_error(tmp.string() + ": cannot write");
    return f;
  }
  void commit() {
    for (const auto& [tmp, final] : staged_) std::filesystem::rename(tmp, final);
    staged_.clear();
  }
  ~Outputs() {
    for (const auto& [tmp, final] : staged_) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
    }
  }

 private:
  std::string dir_;
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> staged_;
};

}  // namespace swarmgrid::app
