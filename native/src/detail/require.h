// Broken invariants (a previous stage's contract, a library that failed) throw with file and
// line; nothing aborts, so Blender survives them and reports the message.
#pragma once

#include <stdexcept>
#include <string>

namespace polycube::detail {

[[noreturn]] inline void fail_at(const char* file, int line, const std::string& what) {
  throw std::logic_error(std::string(file) + ":" + std::to_string(line) + ": " + what);
}

}  // namespace polycube::detail

#define POLYCUBE_FAIL(what) ::polycube::detail::fail_at(__FILE__, __LINE__, (what))
#define POLYCUBE_REQUIRE(cond, what) \
  do {                               \
    if (!(cond)) POLYCUBE_FAIL(what);\
  } while (0)
