"""The commands of shape analysis: ``info``, ``procrustes``, ``test``, ``plot``, and
``figures``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from ..analysis import consecutive_turns
from ..errors import MorphError
from ..geometry import edge_length_spread
from .inputs import keyframe_inputs, names_landmark_files, plural, reader_options


def cmd_info(args) -> int:
    from ..analysis import distance_matrix, frechet_mean
    from ..geometry.weights import vertex_weights
    from ..io import landmark_shapes
    from ..io.meshes import load_keyframes
    from ..manifolds import KendallShapes

    landmarks = names_landmark_files(args.keyframes)
    if landmarks:
        if args.shape_keys:
            raise MorphError("--shape-keys: for a glTF mesh, not landmark files")
        if args.weights_given and args.weights != "uniform":
            raise MorphError(f"--weights {args.weights}: landmarks have no areas; they are "
                             "weighted uniformly (--weights uniform)")
        configs, names = landmark_shapes(args.keyframes, **reader_options(args))
        vertices, faces, w, weighting = list(configs), None, None, "uniform"
        items = None
    else:
        items, faces, names = keyframe_inputs(args.keyframes, args.shape_keys)
        vertices, faces = load_keyframes(items, faces)
        w, weighting = vertex_weights(vertices, faces, args.weights), args.weights
    # The n x n table is printed only for a readable number of shapes (or asked for in full
    # with --json / --csv): no quadratic work for a table nobody can read.
    table = args.json or args.csv or len(vertices) <= INFO_TABLE_MAX
    d = distance_matrix(vertices, weights=w) if table or not landmarks else None
    mean = frechet_mean(vertices, weights=w)
    k, dim = vertices[0].shape
    space = KendallShapes(k, dim, weights=w)
    stack = np.stack(vertices)
    to_mean = space.dist(mean.mean, space.project(stack))
    sizes = space.centroid_size(stack - space.centroid(stack)[:, None, :])
    spread = None if landmarks else edge_length_spread(vertices, faces)
    turns = consecutive_turns(stack, weights=w)
    auto = None if landmarks else _auto_space(items, faces, args)
    if args.json or args.csv:
        return _info_table(args, names, d, to_mean, sizes, mean, spread, landmarks, k, dim,
                           faces, weighting, turns, auto)
    if landmarks:
        print(f"{len(vertices)} specimens, {k} landmarks in {dim}-D")
    else:
        print(f"{len(vertices)} keyframes, {k} vertices, {len(faces)} faces each; "
              "connectivity shared (same vertex count, identical faces)")
    width = max(len(n) for n in names)
    if table:
        print(f"\nRiemannian shape distances (radians, {weighting} weights); the last column "
              "is the distance to the mean, then the shape's number:")
        print(" " * (width + 1) + " ".join(f"{i:>7d}" for i in range(len(names)))
              + "    to mean")
        for i, (name, row) in enumerate(zip(names, d, strict=True)):
            print(f"{name:>{width}s} " + " ".join(f"{v:7.4f}" for v in row)
                  + f"    {to_mean[i]:7.4f}   ({i})")
    else:
        print(f"\nRiemannian shape distance to the mean (radians, {weighting} weights); the "
              f"table of all pairs is shown for at most {INFO_TABLE_MAX} shapes (--csv or "
              "--json write it):")
        for name, dm in zip(names, to_mean, strict=True):
            print(f"{name:>{width}s} {dm:7.4f}")
    state = "converged" if mean.converged else "NOT converged"
    print(f"\nFrechet mean: {state} in {mean.n_iter} iterations, "
          f"variance {mean.variance:.4g} rad^2")
    if len(turns) <= INFO_TABLE_MAX:
        print("\nTurn between consecutive keyframes (degrees): "
              + " ".join(f"{t:.0f}" for t in turns))
    large = np.flatnonzero(turns > TURN_WARNING)
    if len(large) > MAX_TURN_WARNINGS:
        print(f"Warning: {len(large)} consecutive pairs turn by more than {TURN_WARNING:.0f} "
              f"degrees (the first: {names[large[0]]} -> {names[large[0] + 1]}); the morph "
              "turns the shorter way round, which may not be the way you expect")
        large = ()
    for i in large:
        print(f"Warning: {names[i]} -> {names[i + 1]} turns by {turns[i]:.0f} degrees; the "
              "morph turns the shorter way round, which may not be the way you expect (add a "
              "keyframe in between to choose)")
    if spread is not None:
        print("\nEdge lengths against the first keyframe (mean |l/l0 - 1|): "
              + " ".join(f"{100 * x:.1f}%" for x in spread))
        print(f"Space (--space auto, the default): {auto[0]}, because {auto[1]}")
    return 0


def _auto_space(items, faces, args) -> tuple[str, str]:
    """The space ``--space auto`` morphs these keyframes in, and why (the figures it chose
    by): the morph itself is built from the same inputs, as ``animate`` would (so that its
    messages name the same files)."""
    from ..morphs import MeshMorph

    morph = MeshMorph(items, faces, weights=args.weights, closed=args.closed)
    return morph.space, morph.space_reason


#: ``info`` prints the table of all pairwise distances for at most this many shapes.
INFO_TABLE_MAX = 60


#: Beyond this many large turns, ``info`` sums them up in one line.
MAX_TURN_WARNINGS = 5


#: Consecutive keyframes turned by more than this many degrees get a warning from ``info``.
TURN_WARNING = 150.0


def _info_table(args, names, d, to_mean, sizes, mean, spread, landmarks, k, dim, faces,
                weighting, turns, auto) -> int:
    """``info --json`` (everything, one object) or ``--csv`` (one row per shape)."""
    import csv
    import json

    if args.json:
        doc = {"shapes": list(names), "kind": "landmarks" if landmarks else "meshes",
               "points": k, "dimension": dim, "faces": None if faces is None else len(faces),
               "weights": weighting, "distances": np.round(d, 12).tolist(),
               "distance_to_mean": np.round(to_mean, 12).tolist(),
               "centroid_size": sizes.tolist(), "turns_degrees": turns.tolist(),
               "frechet_mean": {"converged": bool(mean.converged), "iterations": mean.n_iter,
                                "variance": mean.variance}}
        if spread is not None:
            doc["edge_length_spread"] = spread.tolist()
            doc["suggested_space"], doc["space_reason"] = auto
        print(json.dumps(doc, indent=2))
        return 0
    w = csv.writer(sys.stdout, lineterminator="\n")
    w.writerow(["shape", *names, "distance_to_mean", "centroid_size"])
    for name, row, dm, size in zip(names, d, to_mean, sizes, strict=True):
        w.writerow([name, *(f"{v:.12g}" for v in row), f"{dm:.12g}", f"{size:.12g}"])
    return 0


def cmd_procrustes(args) -> int:
    from ..analysis import procrustes
    from ..io import landmark_shapes
    from ..io.landmarks import write_landmarks_csv, write_tps
    from ..output import AtomicFile

    suffix = args.output.suffix.lower()
    if suffix not in (".tps", ".csv", ".tsv"):
        raise MorphError(f"{args.output}: aligned coordinates are written as .tps, .csv or "
                         ".tsv")
    if not names_landmark_files(args.shapes):
        raise MorphError("procrustes takes landmark files (.tps, .nts, .csv, .tsv)")
    AtomicFile(args.output, inputs=args.shapes).discard()  # checked before any work
    configs, names = landmark_shapes(args.shapes, **reader_options(args))
    gpa = procrustes(configs, scaling=args.scaling)
    coords = gpa.tangent + gpa.consensus if args.tangent else gpa.aligned
    write = write_tps if suffix == ".tps" else write_landmarks_csv
    write(args.output, coords, names, inputs=args.shapes)
    state = "converged" if gpa.converged else "NOT converged"
    print(f"wrote {args.output} ({len(coords)} aligned configurations, {args.scaling} "
          f"Procrustes, {state} in {gpa.n_iter} iterations; distances to the consensus "
          f"{gpa.distances.min():.4f}..{gpa.distances.max():.4f} rad)")
    return 0


def specimen_groups(args, names: list[str], files: list[Path]) -> list[str] | None:
    """The group of every specimen, from (in this order) the ``--groups`` table (matched on
    the specimen's id, or ``file:id`` with several files), ``--by-file``, ``--group-pattern``
    (a regular expression on the ids: its first parenthesised group, else the whole match),
    or the files' own ``group`` column; None when none of them says."""
    import re

    from ..io.landmarks import load_groups, load_landmarks

    if args.groups is not None:
        table = load_groups(args.groups)
        out = []
        for name in names:
            short = name.split(":", 1)[1] if ":" in name and name not in table else name
            if name in table:
                out.append(table[name])
            elif short in table:
                out.append(table[short])
            else:
                raise MorphError(f"{args.groups}: no group for specimen {name!r}")
        return out
    sets = [load_landmarks(f, **reader_options(args)) for f in files]
    if args.by_file:
        if len(files) < 2:
            raise MorphError("--by-file needs one landmark file per group (at least two)")
        return [f.name for f, lm in zip(files, sets, strict=True) for _ in lm.ids]
    if args.group_pattern is not None:
        try:
            pattern = re.compile(args.group_pattern)
        except re.error as exc:
            raise MorphError(f"--group-pattern: not a regular expression ({exc})") from None
        out = []
        for sid in (i for lm in sets for i in lm.ids):
            match = pattern.search(sid)
            if match is None:
                raise MorphError(f"--group-pattern: specimen {sid!r} does not match "
                                 f"{args.group_pattern!r}")
            out.append(match.group(1) if pattern.groups else match.group(0))
        return out
    if all(lm.groups for lm in sets):
        return [g for lm in sets for g in lm.groups]
    return None


def cmd_test(args) -> int:
    from ..analysis import mean_shape_test, procrustes_anova
    from ..io import landmark_shapes

    if not names_landmark_files(args.shapes):
        raise MorphError("test takes landmark files (.tps, .nts, .csv, .tsv)")
    configs, names = landmark_shapes(args.shapes, **reader_options(args))
    groups = specimen_groups(args, names, list(args.shapes))
    if groups is None:
        raise MorphError("no groups: give --groups FILE, --by-file or --group-pattern REGEX, "
                         "or a landmark CSV with a 'group' column")
    labels = sorted(set(groups), key=groups.index)
    print(f"{len(configs)} specimens of {configs.shape[1]} landmarks in {configs.shape[2]}-D, "
          f"{len(labels)} groups: " + ", ".join(f"{g} ({groups.count(g)})" for g in labels))
    anova = procrustes_anova(configs, groups, permutations=args.permutations, seed=args.seed)
    if len(labels) == 2:
        a = configs[[g == labels[0] for g in groups]]
        b = configs[[g == labels[1] for g in groups]]
        t = mean_shape_test(a, b, permutations=args.permutations, seed=args.seed)
        print(f"\nTwo-sample tests of mean shape (as R's shapes::testmeanshapes; "
              f"{t.p} degrees of freedom, {t.permutations} permutations):")
        print("  test        statistic   table p     permutation p")
        for label, stat, tab, perm in (("Hotelling F", t.H, t.H_table_pvalue, t.H_pvalue),
                                       ("Goodall F", t.G, t.G_table_pvalue, t.G_pvalue),
                                       ("James T2", t.J, t.J_table_pvalue, t.J_pvalue)):
            print(f"  {label:<11} {stat:<11.6g} {tab:<11.4g} {perm:.4g}")
    print(f"\nProcrustes ANOVA (as geomorph's procD.lm(coords ~ group); {anova.permutations} "
          "permutations):")
    print("  source    df   SS          MS          R2       F          p")
    print(f"  group     {anova.df[0]:<4d} {anova.ss[0]:<11.6g} {anova.ms[0]:<11.6g} "
          f"{anova.r_squared:<8.4f} {anova.f:<10.5g} {anova.p_value:.4g}")
    print(f"  residual  {anova.df[1]:<4d} {anova.ss[1]:<11.6g} {anova.ms[1]:<11.6g}")
    print(f"  total     {anova.df[0] + anova.df[1]:<4d} {anova.ss_total:<11.6g}")
    return 0


def cmd_plot(args) -> int:
    from ..geometry.weights import vertex_weights
    from ..io import landmark_shapes
    from ..io.landmarks import load_links
    from ..io.meshes import load_keyframes
    from ..morphs.landmark import LandmarkMorph
    from ..morphs.mesh_morph import MeshMorph
    from ..output import AtomicFile
    from ..render import plot_distances, plot_mds, plot_modes, plot_pca, plot_scree, save_figure
    from ..render.plots import FIGURE_SUFFIXES

    if args.output.suffix.lower() not in FIGURE_SUFFIXES:
        raise MorphError(f"{args.output}: a figure must end in {', '.join(FIGURE_SUFFIXES)}")
    inputs = [*args.shapes, *([args.links] if args.links else [])]
    AtomicFile(args.output, inputs=inputs).discard()  # checked before any work
    faces = links = None
    if names_landmark_files(args.shapes):
        configs, names = landmark_shapes(args.shapes, **reader_options(args))
        shapes, w = list(configs), None
        if args.links:
            links = load_links(args.links, configs.shape[1])
    else:
        if args.links:
            raise MorphError("--links: only for landmark files (.tps, .nts, .csv, .tsv)")
        items, faces, names = keyframe_inputs(args.shapes, args.shape_keys)
        shapes, faces = load_keyframes(items, faces)
        w = vertex_weights(shapes, faces, args.weights)
    if args.kind in ("pca", "scree", "modes") and len(shapes) < 3:
        raise MorphError(f"{args.kind} needs at least 3 shapes, got {len(shapes)}")
    groups = None
    asked = args.groups is not None or args.by_file or args.group_pattern is not None
    if asked or args.outline != "none":
        if args.kind not in ("pca", "mds"):
            raise MorphError(f"--groups, --by-file, --group-pattern and --outline are for plot "
                             f"pca and plot mds, not {args.kind}")
    if args.kind in ("pca", "mds") and names_landmark_files(args.shapes):
        groups = specimen_groups(args, names, list(args.shapes))  # a group column colours too
    if args.outline != "none" and groups is None:
        raise MorphError("--outline needs groups (--groups, --by-file, --group-pattern)")
    scatter = {"groups": groups, "outline": args.outline, "show_labels": not args.no_labels}
    if args.kind == "distances":
        fig = plot_distances(shapes, labels=names, weights=w)
    elif args.kind == "mds":
        fig = plot_mds(shapes, labels=names, weights=w, **scatter)
    elif args.kind == "scree":
        fig = plot_scree(shapes, weights=w)
    elif args.kind == "modes":
        fig = plot_modes(shapes, n_modes=args.modes, weights=w, faces=faces, links=links)
    else:
        curve = None
        if args.curve:
            morph = (LandmarkMorph(np.stack(shapes)) if faces is None
                     else MeshMorph(shapes, faces, weights=w, pose="fixed", space="kendall"))
            curve = morph.frames(morph.sample_times(CURVE_SAMPLES))
        fig = plot_pca(shapes, components=args.components, labels=names, weights=w,
                       curve=curve, **scatter)
    path = save_figure(fig, args.output, inputs=inputs)
    print(f"wrote {path} ({args.kind}, {plural(len(shapes), 'shape')})")
    return 0


#: Samples of the morph curve drawn by ``plot pca --curve``.
CURVE_SAMPLES = 200


def cmd_figures(args) -> int:
    from ..paper.figures import write_figures

    for path in write_figures(args.output, force=args.force):
        print(f"wrote {path}")
    return 0


def cmd_examples(args) -> int:
    """The bundled example sets, where they are, and a command for each."""
    from ..io.examples import EXAMPLE_SETS, LANDMARK_SETS, example_keyframes, example_landmarks

    print("Bundled examples (name them in place of files, from any folder):")
    for name in EXAMPLE_SETS:
        paths = example_keyframes(name)
        print(f"  {name:<9} {plural(len(paths), 'keyframe')} (PLY meshes) in {paths[0].parent}")
    for name in LANDMARK_SETS:
        tps, links = example_landmarks(name)
        print(f"  {name:<9} landmark specimens: {tps} (links: {links})")
    print("\nFor example:\n  morph animate tube -o tube.gif\n"
          "  morph animate limb --space deformation --compare kendall -o limb.gif\n"
          "  morph info starfish\n  morph plot pca fish -o fish-pca.png")
    return 0
