# Defensive import of the compiled core `polycube`. Registration never fails because of it:
# when it cannot be imported, `module()` returns None and `error()` says why (the panel shows it).

import os
import sys

_module = None
_error = ""


def _candidate_dirs():
    env = os.environ.get("POLYCUBE_BUILD_DIR")
    if env:   # the dir holding the package polycube, or the CMake build dir (it in python/)
        yield env
        yield os.path.join(env, "python")
    here = os.path.dirname(os.path.realpath(__file__))
    # Development checkout: <repo>/addon -> <repo>/build/python
    yield os.path.join(os.path.dirname(here), "build", "python")


def load():
    """Import `polycube` (wheel, sys.path, or the development build dir). Idempotent."""
    global _module, _error
    if _module is not None:
        return _module
    try:
        import polycube  # noqa: F401  (extension wheel or sys.path)
        _module, _error = polycube, ""
        return _module
    except Exception as exc:  # ImportError, or a broken shared library
        first = exc
    for d in _candidate_dirs():
        if os.path.isdir(d) and d not in sys.path:
            sys.path.append(d)
            try:
                import polycube
                _module, _error = polycube, ""
                return _module
            except Exception:
                sys.path.remove(d)
    _error = "native module 'polycube' could not be loaded: %s" % first
    return None


def module():
    return _module


def error():
    return _error
