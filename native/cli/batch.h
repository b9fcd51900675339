// `polycube batch ...`: many meshes on Dask, run by the Python package (polycube.batch).
#pragma once

// Replaces this process by `PYTHON -m polycube.batch ARGS...` (argv[2..]): PYTHON is
// $POLYCUBE_PYTHON, else the Python the module was built for; the package beside this binary
// (build/python) goes first on PYTHONPATH and $POLYCUBE_CLI names this binary for the tasks.
// Returns 1 with a message on stderr only when Python cannot be run.
int exec_batch(int argc, char** argv);
