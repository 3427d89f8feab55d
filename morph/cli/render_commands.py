"""The commands that render: ``animate``, ``modes``, ``view``, ``demo``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import MorphError
from ..morphs.blend import BLENDS
from .inputs import (
    DEMO_SET,
    build_compare,
    build_morph,
    camera_and_style,
    check_color_options,
    frame_count,
    keyframe_count,
    keyframe_inputs,
    landmark_camera,
    names_landmark_files,
    output_size,
    picture_options,
    plural,
    reader_options,
    space_note,
    worker_count,
)
from .options import Parser, add_morph_options, add_render_options


def _animate(args, keyframes=None) -> int:
    from ..render import open_writer, render_morph

    keyframes = keyframes or args.keyframes
    n_frames = frame_count(args, len(keyframes) if len(keyframes) > 1 else keyframe_count(args))
    camera, style = camera_and_style(args)
    look = picture_options(args)
    # The output is checked (and its temporary file made) before anything expensive is built.
    writer = open_writer(args.output, args.fps, inputs=keyframes, force=args.force,
                         colors=args.colors, crf=args.crf)
    try:
        morph = build_morph(args, keyframes)
        compare = None
        if args.compare:
            compare = build_compare(args, morph)
        info = render_morph(morph, writer, n_frames=n_frames, fps=args.fps,
                            compare=compare, camera=camera, style=style, quiet=args.quiet,
                            jobs=worker_count(args), scheduler=args.scheduler, **look)
    except BaseException:
        writer.discard()
        raise
    if not args.quiet:
        print(f"wrote {info.path} ({plural(info.n_frames, 'frame')}, {info.size[0]}x{info.size[1]}"
              f"{output_size(info.path)}{space_note(morph)})")
    return 0


def cmd_animate(args) -> int:
    if names_landmark_files(args.keyframes):
        return _animate_landmarks(args)
    if args.links is not None:
        raise MorphError("--links: only for landmark files (.tps, .nts, .csv, .tsv)")
    return _animate(args)


def _animate_landmarks(args) -> int:
    from ..io import landmark_shapes
    from ..io.landmarks import load_links
    from ..morphs.landmark import LandmarkMorph
    from ..render import open_writer, render_landmarks

    if args.space == "deformation" or args.compare == "deformation":
        raise MorphError("the deformation space needs meshes (faces); landmarks morph in "
                         "Kendall shape space")
    if args.shape_keys is not None:
        raise MorphError("--shape-keys: needs a single glTF keyframe file (.glb, .gltf)")
    look = picture_options(args)
    configs, _ = landmark_shapes(args.keyframes, **reader_options(args))
    n_frames = frame_count(args, len(configs))
    inputs = [*args.keyframes, *([args.links] if args.links else [])]
    writer = open_writer(args.output, args.fps, inputs=inputs, force=args.force,
                         colors=args.colors, crf=args.crf)
    try:
        options = {"times": args.times, "closed": args.closed}
        morph = LandmarkMorph(configs, method=args.method, **options)
        compare = None
        if args.compare:
            method = args.compare if args.compare in BLENDS else (
                args.method if args.method not in BLENDS else "optimal")
            compare = LandmarkMorph(configs, method=method, **options)
        links = load_links(args.links, morph.n_landmarks) if args.links else None
        _, style = camera_and_style(args)
        info = render_landmarks(morph, writer, links=links, n_frames=n_frames, fps=args.fps,
                                compare=compare, camera=landmark_camera(args, morph.dim),
                                style=style, quiet=args.quiet, jobs=worker_count(args),
                                scheduler=args.scheduler, **look)
    except BaseException:
        writer.discard()
        raise
    if not args.quiet:
        print(f"wrote {info.path} ({plural(info.n_frames, 'frame')}, "
              f"{info.size[0]}x{info.size[1]}, "
              f"{len(configs)} configurations of {morph.n_landmarks} landmarks"
              f"{output_size(info.path)})")
    return 0


def cmd_modes(args) -> int:
    from ..analysis import tangent_pca
    from ..geometry.weights import vertex_weights
    from ..io.meshes import load_keyframes
    from ..render import open_writer, render_frames
    from ..render.framing import TITLE_BAND, fit_view

    frame_count(args, 2)  # the size and frame-count bounds of animate
    landmarks = names_landmark_files(args.keyframes)
    if not landmarks and args.links is not None:
        raise MorphError("--links: only for landmark files (.tps, .nts, .csv, .tsv)")
    inputs = [*args.keyframes, *([args.links] if args.links else [])]
    if args.grid is not None:
        from ..output import AtomicFile
        from ..render.plots import FIGURE_SUFFIXES

        if args.grid.suffix.lower() not in FIGURE_SUFFIXES:
            raise MorphError(f"--grid: {args.grid} must end in {', '.join(FIGURE_SUFFIXES)}")
        AtomicFile(args.grid, inputs=inputs).discard()  # checked before any work
    writer = open_writer(args.output, args.fps, inputs=inputs, force=args.force,
                         colors=args.colors, crf=args.crf)
    try:
        if landmarks:
            from ..io import landmark_shapes
            from ..io.landmarks import load_links

            configs, _ = landmark_shapes(args.keyframes, **reader_options(args))
            vertices, w = list(configs), None
            faces = (load_links(args.links, configs.shape[1]) if args.links
                     else np.empty((0, 2), np.int64))
        else:
            items, faces, _ = keyframe_inputs(args.keyframes, args.shape_keys)
            vertices, faces = load_keyframes(items, faces)
            w = vertex_weights(vertices, faces, args.weights)
        if len(vertices) < 3:
            raise MorphError(f"modes of variation need at least 3 shapes, got {len(vertices)}")
        pca = tangent_pca(vertices, weights=w)
        n_modes = min(args.modes, len(pca.components))
        if n_modes < args.modes:
            import warnings

            from ..errors import InputWarning

            warnings.warn(f"--modes {args.modes}: {plural(len(vertices), 'shape')} carry "
                          f"{plural(n_modes, 'mode')} of variation; showing {n_modes}",
                          InputWarning, stacklevel=2)
        amplitude = args.sigma * np.sin(2 * np.pi * np.arange(args.frames) / args.frames)
        dim = vertices[0].shape[1]

        def mode_frames():  # lazily, 16 frames at a time: memory does not grow with --frames
            for start in range(0, args.frames, 16):
                chunk = [pca.mode_shape(i, amplitude[start : start + 16])
                         for i in range(n_modes)]
                if dim == 2:  # landmarks in the z = 0 plane
                    chunk = [np.concatenate([c, np.zeros(c.shape[:-1] + (1,))], axis=-1)
                             for c in chunk]
                yield from zip(*chunk, strict=True)

        used = None if landmarks else np.unique(faces)
        labels = tuple(f"mode {i + 1} ({100 * pca.explained_variance_ratio[i]:.1f}%)"
                       for i in range(n_modes))
        camera, style = camera_and_style(args, labels)
        if landmarks:
            camera = landmark_camera(args, dim)
        width, height = style.size
        camera, bounds = fit_view((x for frame in mode_frames() for x in frame), camera,
                                  width / n_modes / height, used, TITLE_BAND)
        info = render_frames(mode_frames(), faces, writer, n_frames=args.frames, bounds=bounds,
                             fps=args.fps, camera=camera, style=style, quiet=args.quiet,
                             jobs=worker_count(args), scheduler=args.scheduler)
    except BaseException:
        writer.discard()
        raise
    if not args.quiet:
        print(f"wrote {info.path} ({plural(n_modes, 'mode')}, "
              f"{plural(info.n_frames, 'frame')}, +-{args.sigma:g} "
              f"standard deviations{output_size(info.path)})")
    if args.grid is not None:
        from ..render import plot_modes, save_figure

        sig = args.sigma
        fig = plot_modes(vertices, n_modes=n_modes, sigmas=(-sig, -sig / 2, 0, sig / 2, sig),
                         weights=w, faces=None if landmarks else faces,
                         links=faces if landmarks and len(faces) else None)
        save_figure(fig, args.grid, inputs=inputs)
        if not args.quiet:
            print(f"wrote {args.grid}")
    return 0


def cmd_view(args) -> int:
    from ..render.preview import Preview, display_problem

    problem = display_problem()  # before anything is built, and before VTK touches it
    if problem is not None:
        raise MorphError(f"morph view needs a display: {problem}; write an animation with "
                         "morph animate instead")
    if names_landmark_files(args.keyframes):
        raise MorphError("morph view shows meshes; for landmark files use morph animate")
    check_color_options(args)
    morph = build_morph(args)
    compare = build_compare(args, morph) if args.compare else None
    camera, style = camera_and_style(args)
    preview = Preview([morph] + ([compare] if compare is not None else []),
                      n_frames=args.frames, fps=args.fps, camera=camera, style=style,
                      color_by=args.color_by, cmap=args.cmap)
    try:
        preview.show()
    finally:
        preview.close()
    return 0


def cmd_demo(args) -> int:
    from ..io.examples import example_keyframes

    keyframes = example_keyframes(DEMO_SET)
    out = args.output
    if out is None:  # the default, relative to the current folder
        out = Path("renders") / "demo.gif"
        out.parent.mkdir(exist_ok=True)
    # The demo is `morph animate` with these options: parsed as that command's own.
    parser = Parser(prog="morph demo")
    parser.add_argument("keyframes", nargs="+", type=Path)
    add_morph_options(parser)
    add_render_options(parser)
    ns = parser.parse_args([*map(str, keyframes), "-o", str(out), "--closed", "--fps", "20",
                            "--frames", str(args.frames), "--size", "x".join(map(str, args.size)),
                            "--compare", "linear", "--color-by", "strain", "--azimuth", "30",
                            "--elevation", "35",
                            *(["--quiet"] if args.quiet else [])])
    return _animate(ns, keyframes)


def cmd_still(args) -> int:
    """One frame of the morph at time ``--at`` as a PNG."""
    from ..output import AtomicFile
    from ..render import render_still

    if args.output.suffix.lower() != ".png":
        raise MorphError(f"{args.output}: a still is written as .png")
    check_color_options(args)
    if names_landmark_files(args.keyframes):
        raise MorphError("still: renders meshes; for landmark files use morph plot or "
                         "morph animate")
    AtomicFile(args.output, inputs=args.keyframes).discard()  # checked before any work
    morph = build_morph(args)
    lo, hi = float(morph.times[0]), float(morph.times[-1])
    t = (lo + hi) / 2 if args.at is None else args.at
    if not lo <= t <= hi:
        raise MorphError(f"--at {t:g}: outside the keyframe times {lo:g}..{hi:g}")
    camera, style = camera_and_style(args)
    x, values = morph.frame(t), None
    if args.color_by is not None:
        import dataclasses

        from ..render.color_fields import VertexField

        field = VertexField(args.color_by, morph.keyframes, morph.faces, morph.times,
                            morph.closed, 1.0, 1)
        values = field.strain(np.array([t]), x[None])[0]
        style = dataclasses.replace(style, color_scale=field.scale(values, args.cmap))
    render_still(x, morph.faces, args.output, camera=camera, style=style,
                 inputs=args.keyframes, values=values)
    print(f"wrote {args.output} (t = {t:g} of {lo:g}..{hi:g}, {style.size[0]}x"
          f"{style.size[1]})")
    return 0
