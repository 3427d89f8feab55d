"""The bundled example keyframe sets, shipped as the package data ``morph.example_meshes``.

Each folder holds one set (``tube/tube-1.ply``, ...); ``generate.py`` makes them. Use
:func:`morph.example_keyframes` to get their paths.
"""
