# Polycube Shape Space — Blender add-on.
#
# Mark a polycube layout graph on a closed mesh as seams, validate it, generate the polycube
# polyhedron and explore its shape space with one slider per basis vector. All geometry is done
# by the native module `polycube`; this package only moves data between bpy and numpy.

bl_info = {
    "name": "Polycube Shape Space",
    "author": "Polycube Shape Space developers",
    "version": (0, 1, 0),
    "blender": (4, 2, 0),
    "location": "View3D > Sidebar > Polycube",
    "description": "Polycube polyhedra from a seam graph, with the shape space as sliders",
    "category": "Mesh",
}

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
