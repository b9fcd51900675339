// Broken invariants (a previous stage's contract, a library that failed) throw with file and
// line; nothing aborts, so Blender survives them and reports the message.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace polycube::detail {

// The file as a path in the repository (native/...): where it was built is no user's business.
[[noreturn]] inline void fail_at(const char* file, int line, const std::string& what) {
  const std::string_view path(file);
  const size_t in_repo = path.rfind("native/");
  throw std::logic_error(std::string(path.substr(in_repo == std::string_view::npos ? 0 : in_repo)) + ":" +
                         std::to_string(line) + ": " + what);
}

}  // namespace polycube::detail

#define POLYCUBE_FAIL(what) ::polycube::detail::fail_at(__FILE__, __LINE__, (what))
#define POLYCUBE_REQUIRE(cond, what) \
  do {                               \
    if (!(cond)) POLYCUBE_FAIL(what);\
  } while (0)
