// Milliseconds per stage into the time_ms map that every stage reports.
#pragma once

#include <chrono>
#include <map>
#include <string>

namespace polycube::detail {

class StageTimer {
 public:
  explicit StageTimer(std::map<std::string, double>& out) : out_(out) {}
  // Adds the time since the previous lap (or construction) to `stage`.
  void lap(const std::string& stage) {
    const auto now = std::chrono::steady_clock::now();
    out_[stage] += std::chrono::duration<double, std::milli>(now - last_).count();
    last_ = now;
  }

 private:
  std::map<std::string, double>& out_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace polycube::detail
