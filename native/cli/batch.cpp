// `polycube batch`: the batch runner is Python (Dask); this hands the command line to it.
#include "batch.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <system_error>
#include <unistd.h>
#include <vector>

int exec_batch(int argc, char** argv) {
  const char* env = std::getenv("POLYCUBE_PYTHON");
#ifdef POLYCUBE_BATCH_PYTHON
  const std::string python = env && *env ? env : POLYCUBE_BATCH_PYTHON;
#else
  const std::string python = env ? env : "";
#endif
  const char* hint = "set POLYCUBE_PYTHON to a Python 3.11 with dask[distributed] and pyarrow "
                     "(.ci/requirements.txt; docs/usage.md, Batch)";
  if (python.empty()) return std::cerr << "polycube batch: no Python: " << hint << "\n", 1;
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path package = self.parent_path() / "python";
    if (std::filesystem::exists(package / "polycube" / "__init__.py", ec)) {
      const char* old = std::getenv("PYTHONPATH");
      const std::string path = package.string() + (old && *old ? ":" + std::string(old) : "");
      setenv("PYTHONPATH", path.c_str(), 1);
    }
    setenv("POLYCUBE_CLI", self.c_str(), 1);
  }
  std::vector<char*> args = {const_cast<char*>(python.c_str()), const_cast<char*>("-m"),
                             const_cast<char*>("polycube.batch")};
  for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  execv(python.c_str(), args.data());
  std::cerr << "polycube batch: cannot run " << python << ": " << std::strerror(errno) << "; "
            << hint << "\n";
  return 1;
}
