# Polycube Shape Space — Blender add-on.
#
# Mark a polycube layout graph on a closed mesh as seams, validate it, generate the polycube
# polyhedron and explore its shape space with one slider per basis vector. All geometry is done
# by the native module `polycube`; this package only moves data between bpy and numpy.
# Installed as a Blender 4.2+ extension: name, version and requirements are in
# blender_manifest.toml.

import bpy

from . import native, properties, operators, panels

_modules = (properties, operators, panels)


def register():
    native.load()
    for m in _modules:
        m.register()


def unregister():
    for m in reversed(_modules):
        m.unregister()
