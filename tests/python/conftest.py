import os
import sys
import tarfile
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
BUILD = Path(os.environ.get("POLYCUBE_BUILD_DIR", ROOT / "build"))
sys.path.insert(0, str(BUILD / "python"))

import polycube  # noqa: E402


@pytest.fixture(scope="session")
def cli():
    exe = BUILD / "polycube"
    assert exe.exists(), f"build the CLI first: {exe}"
    return str(exe)


@pytest.fixture(scope="session")
def cgal_off(tmp_path_factory):
    """data/meshes/<name>.off of Debian's libcgal-demo (extracted on first use): femur (a scan with
    two handles too small for a polycube tunnel), elephant (a curled tail and trunk: handles
    within about 4 % of the area each), elk and couplingdown (coarse: quads fold over them)."""
    archive = "/usr/share/doc/libcgal-demo/data.tar.gz"
    if not os.path.exists(archive):
        pytest.fail("libcgal-demo is not installed (.ci/setup installs it)")
    d = tmp_path_factory.mktemp("cgal")

    def path(name):
        member = "data/meshes/%s.off" % name
        if not (d / member).exists():
            with tarfile.open(archive) as tar:
                tar.extract(member, d)
        return d / member
    return path


def generated(seed=1, genus=0, deform=True, **kw):
    """A random polycube from the shared generator, deformed or exact."""
    opts = dict(seed=seed, genus=genus, boxes=2, target_triangles=3000)
    if deform:
        opts.update(smooth=0.3, bend=0.3, noise=0.1)
    opts.update(kw)
    return polycube.random_polycube(**opts)


def diagonal(V):
    return float(np.linalg.norm(V.max(axis=0) - V.min(axis=0)))


def write_obj(path, V, F, seams):
    with open(path, "w") as f:
        for v in V:
            f.write("v %.17g %.17g %.17g\n" % tuple(v))
        for t in F:
            f.write("f %d %d %d\n" % tuple(t + 1))
        for s in seams:
            f.write("l %d %d\n" % tuple(s + 1))


def pytest_configure(config):
    # Tiers: -m "not slow" is the fast loop; CI runs every tier.
    config.addinivalue_line("markers", "real: real meshes (Debian's libcgal-demo, the gmsh CAD parts)")
    config.addinivalue_line("markers", "slow: more than a few seconds")
