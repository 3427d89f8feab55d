"""The argument parser of every command, with their help texts and examples.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from .. import __version__
from ..export.targets import DEFAULT_TOLERANCE, TARGET_KINDS
from ..morphs.base import MAX_FRAMES
from ..morphs.blend import BLENDS
from ..morphs.mesh_morph import SPACES
from ..render import PLOT_KINDS
from ..render.color_fields import COLOR_FIELDS
from .analysis_commands import (
    cmd_examples,
    cmd_figures,
    cmd_info,
    cmd_plot,
    cmd_procrustes,
    cmd_test,
)
from .export_command import cmd_export
from .options import (
    Formatter,
    Parser,
    add_color_options,
    add_force_option,
    add_group_options,
    add_landmark_file_options,
    add_look_options,
    add_morph_options,
    add_output_options,
    add_parallel_options,
    add_render_options,
    add_shape_keys_option,
    add_transparent_option,
    add_weights_option,
    number_parser,
    parse_pair,
    parse_size,
    positive_parser,
)
from .render_commands import cmd_animate, cmd_demo, cmd_modes, cmd_still, cmd_view

EXAMPLES = {
    "animate": """examples:
  morph animate tube -o tube.gif
  morph animate a.obj b.obj c.obj -o morph.mp4 --frames 120 --size 1280x720
  morph animate starfish -o cmp.gif --compare linear --closed --size 960x480
  morph animate limb -o limb.gif --space deformation --compare kendall --color-by strain
  morph animate tube -o frames/ --camera steady --transparent
  morph animate a.obj b.obj -o frames/ --times 0,2 --method alpha --pose fixed""",
    "export": """examples:
  morph export tube -o tube.glb
  morph export a.obj b.obj c.obj -o walk.glb --space deformation --tolerance 1e-5
  morph export limb -o limb.usdc --fps 30
  morph export tube -o tube-frames --frames 30
  morph export a.obj b.obj -o out --format obj --method geodesic""",
    "view": """examples:
  morph view starfish --compare linear --closed
  morph view limb --space deformation --compare kendall""",
    "examples": """examples:
  morph examples
  morph animate tube -o tube.gif""",
    "still": """examples:
  morph still limb --space deformation -t 1.5 -o limb.png
  morph still tube -o tube.png --size 800x600 --azimuth 60
  morph still limb -t 2.5 -o limb-strain.png --color-by strain""",
    "test": """examples:
  morph test gorf.tps gorm.tps --by-file
  morph test skulls.tps --groups sexes.csv --permutations 9999""",
    "procrustes": """examples:
  morph procrustes fish -o aligned.tps
  morph procrustes a.tps b.tps -o aligned.csv --scaling full --tangent""",
    "plot": """examples:
  morph plot distances tube -o distances.png
  morph plot pca specimens.tps -o pca.svg --curve
  morph plot modes specimens.tps -o modes.pdf --links links.txt""",
    "info": """examples:
  morph info tube
  morph info walk/*.obj --closed   # which space animate --closed would take, and why""",
    "modes": """examples:
  morph modes poses/*.obj -o modes.gif --modes 3 --size 960x320
  morph modes shapes/*.ply -o modes.mp4 --sigma 3 --frames 96""",
    "demo": """examples:
  morph demo                      # writes renders/demo.gif
  morph demo -o starfish.gif --frames 60""",
    "figures": """examples:
  morph figures                   # the paper's examples into renders/figures/""",
}


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="morph", formatter_class=Formatter,
        description="Morph keyframe meshes along C1 curves in shape space (per-face rotations "
                    "and stretches, or Kendall's) and render the result as GIF/MP4, or export "
                    "it to glTF/USD.",
        epilog="run 'morph COMMAND --help' for the options of a command")
    parser.add_argument("--version", action="version", version=f"morph {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND",
                                parser_class=Parser)

    def add(name, func, help_text):
        p = sub.add_parser(name, help=help_text, description=help_text, epilog=EXAMPLES[name],
                           formatter_class=Formatter)
        p.set_defaults(func=func)
        return p

    p = add("animate", cmd_animate, "render a morph between keyframe meshes to GIF/MP4/PNGs")
    p.add_argument("keyframes", nargs="+", type=Path, metavar="KEYFRAME",
                   help="keyframe meshes (OBJ/PLY/OFF) sharing connectivity, in order")
    add_morph_options(p)
    add_render_options(p)

    p = add("export", cmd_export,
            "write the morph for other tools: a glTF morph-target animation (.glb/.gltf), a "
            "USD point cache (.usd/.usda/.usdc) or a folder of mesh files")
    p.add_argument("keyframes", nargs="+", type=Path, metavar="KEYFRAME",
                   help="keyframe meshes sharing connectivity, or one glTF with shape keys")
    p.add_argument("-o", "--output", required=True, type=Path, metavar="OUT",
                   help="a .glb/.gltf/.usd/.usda/.usdc file, or a folder for a mesh sequence "
                        "(a new one, or a previous export of the same format)")
    add_force_option(p)
    length = p.add_mutually_exclusive_group()
    length.add_argument("--frames", type=positive_parser(int, MAX_FRAMES), metavar="N",
                        help="number of frames (default: 60 for a mesh sequence; for an "
                             "animation file, --duration times --fps)")
    length.add_argument("--duration", type=positive_parser(float, 86400.0), metavar="S",
                        help="animation length in seconds (default: 1 s per keyframe interval)")
    p.add_argument("--fps", type=number_parser(float, 0.1, 240.0), default=24.0,
                   help="animation samples per second")
    p.add_argument("--targets", choices=TARGET_KINDS,
                   help="glTF morph targets: auto (exact when the morph allows it, else "
                        "compressed), span, blend, compressed, or frames (one per sample: at "
                        "most two active at a time)")
    p.add_argument("--tolerance", type=positive_parser(float, 1.0), metavar="REL",
                   help="compressed glTF targets: largest vertex error relative to the "
                        f"bounding-box diagonal (default {DEFAULT_TOLERANCE:g})")
    p.add_argument("--format", default="ply", choices=("ply", "obj"),
                   help="mesh file format of a sequence")
    add_morph_options(p)

    p = add("info", cmd_info, "vertex/face counts, connectivity check, pairwise shape distances")
    p.add_argument("keyframes", nargs="+", type=Path, metavar="KEYFRAME",
                   help="meshes sharing connectivity, or landmark files (.tps, .nts, .csv, "
                        ".tsv: every specimen)")
    add_weights_option(p)
    add_landmark_file_options(p)
    add_shape_keys_option(p)
    p.add_argument("--closed", action="store_true",
                   help="the keyframes loop (as animate --closed): the space --space auto "
                        "would take then also judges the turn from the last back to the first")
    table = p.add_mutually_exclusive_group()
    table.add_argument("--json", action="store_true",
                       help="print everything as one JSON object (for scripts, R, pandas)")
    table.add_argument("--csv", action="store_true",
                       help="print a CSV table: the distance matrix, the distance to the mean "
                            "and the centroid size of each shape")

    p = add("modes", cmd_modes, "animate the first modes of variation of a shape set (tangent PCA)")
    p.add_argument("keyframes", nargs="+", type=Path, metavar="SHAPE",
                   help="meshes sharing connectivity (at least 3)")
    g = p.add_argument_group("modes")
    add_output_options(g)
    g.add_argument("--modes", type=positive_parser(int, 16), default=3,
                   help="number of modes, side by side (default 3, as plot modes; at most "
                        "n - 1 for n shapes)")
    g.add_argument("--sigma", type=positive_parser(float, 100.0), default=2.0,
                   help="amplitude, in standard deviations along each mode")
    g.add_argument("--grid", type=Path, metavar="STILL",
                   help="also write a still: modes as rows, -2 sigma .. +2 sigma as columns "
                        "(.png, .svg or .pdf)")
    g.add_argument("--frames", type=positive_parser(int, MAX_FRAMES), default=48, metavar="N",
                   help="frames of one oscillation")
    add_weights_option(g)
    add_landmark_file_options(p)
    add_shape_keys_option(g)
    add_look_options(p)
    add_parallel_options(p)

    add("examples", cmd_examples, "list the bundled example sets (usable by name in place of "
                                  "files)")

    p = add("still", cmd_still, "one frame of the morph, at a given time, as a PNG")
    p.add_argument("keyframes", nargs="+", type=Path, metavar="KEYFRAME",
                   help="keyframe meshes sharing connectivity, or one glTF with shape keys")
    p.add_argument("-o", "--output", required=True, type=Path, metavar="OUT.png")
    p.add_argument("-t", "--at", type=number_parser(float), metavar="T",
                   help="the time (in keyframe times; default: half-way)")
    p.add_argument("--size", type=parse_size, default=(640, 480), metavar="WxH",
                   help="picture size (default 640x480)")
    add_morph_options(p)
    add_look_options(p)
    g = p.add_argument_group("picture")
    add_color_options(g, ("strain",),
                      "colour by strain: each vertex's largest relative change of edge length "
                      "against the keyframes' own lengths blended in time (%%), with a colour "
                      "bar (speed and distance: morph animate)", "(default: coolwarm)")
    add_transparent_option(g)

    p = add("view", cmd_view, "open an interactive preview: a time slider, play/pause "
                              "(space), frame steps (left/right arrows)")
    p.add_argument("keyframes", nargs="+", type=Path, metavar="KEYFRAME",
                   help="keyframe meshes sharing connectivity, or one glTF with shape keys")
    add_morph_options(p)
    g = p.add_argument_group("preview")
    g.add_argument("--compare", choices=BLENDS + SPACES,
                   help="show side by side: a vertex blend, or the morph in another space")
    g.add_argument("--frames", type=positive_parser(int, MAX_FRAMES), default=96, metavar="N",
                   help="frames of one pass when playing")
    g.add_argument("--fps", type=number_parser(float, 0.1, 240.0), default=24.0,
                   help="frames per second when playing")
    g.add_argument("--size", type=parse_size, default=(960, 540), metavar="WxH",
                   help="window size")
    add_color_options(g, COLOR_FIELDS,
                      "colour by strain, speed or distance (see morph animate --help), on one "
                      "scale from the --frames samples, with a colour bar",
                      "(default: coolwarm for strain, viridis otherwise)")
    add_look_options(p)

    p = add("procrustes", cmd_procrustes,
            "generalised Procrustes analysis of landmark files: write the aligned coordinates")
    p.add_argument("shapes", nargs="+", type=Path, metavar="LANDMARKS",
                   help="landmark files (.tps, .nts, .csv, .tsv: every specimen)")
    p.add_argument("-o", "--output", required=True, type=Path, metavar="OUT",
                   help="the aligned coordinates: .tps, .csv or .tsv")
    p.add_argument("--scaling", default="partial", choices=("partial", "full"),
                   help="partial (unit centroid size, as geomorph's gpagen) or full "
                        "(each scaled onto the consensus, as shapes::procGPA)")
    p.add_argument("--tangent", action="store_true",
                   help="write the Procrustes tangent coordinates (projected onto the "
                        "tangent space at the consensus, plus the consensus)")
    add_landmark_file_options(p)

    p = add("test", cmd_test, "tests of mean shape between groups of landmark specimens "
                              "(Hotelling, Goodall, James; Procrustes ANOVA)")
    p.add_argument("shapes", nargs="+", type=Path, metavar="LANDMARKS",
                   help="landmark files (.tps, .nts, .csv, .tsv: every specimen)")
    add_group_options(p)
    p.add_argument("--permutations", type=positive_parser(int, 1_000_000), default=999,
                   metavar="N", help="permutations for the p-values (default 999)")
    p.add_argument("--seed", type=int, default=0, help="of the permutations (default 0)")
    add_landmark_file_options(p)

    p = add("plot", cmd_plot, "pictures of a shape set: distance heatmap, MDS, PCA scores, "
                              "scree plot, modes of variation")
    p.add_argument("kind", choices=PLOT_KINDS, help="what to draw")
    p.add_argument("shapes", nargs="+", type=Path, metavar="SHAPE",
                   help="meshes sharing connectivity, or landmark files (every specimen)")
    p.add_argument("-o", "--output", required=True, type=Path, metavar="OUT",
                   help="the figure: .png, .svg or .pdf")
    p.add_argument("--components", type=parse_pair, default="1,2", metavar="I,J",
                   help="pca: the two components to plot, from 1")
    p.add_argument("--curve", action="store_true",
                   help="pca: draw the C1 morph through the shapes, in their order")
    add_group_options(p, "pca, mds: colour the points by group (with a legend); ")
    p.add_argument("--outline", default="none", choices=("none", "hull", "ellipse"),
                   help="pca, mds with groups: each group's convex hull or 95%% ellipse")
    p.add_argument("--no-labels", action="store_true", help="pca, mds: no point labels")
    p.add_argument("--modes", type=positive_parser(int, 16), default=3,
                   help="modes: how many rows (at most n - 1 for n shapes)")
    p.add_argument("--links", type=Path, metavar="FILE",
                   help="landmarks: pairs of landmark numbers (from 1) to draw as lines")
    add_weights_option(p)
    add_landmark_file_options(p)
    add_shape_keys_option(p)

    p = add("demo", cmd_demo, "morph the bundled starfish keyframes next to a linear blend")
    p.add_argument("-o", "--output", type=Path, metavar="OUT",
                   help="output .gif/.mp4/folder (default: renders/demo.gif)")
    p.add_argument("--frames", type=positive_parser(int, MAX_FRAMES), default=100, metavar="N",
                   help="number of frames")
    p.add_argument("--size", type=parse_size, default=(960, 480), metavar="WxH", help="frame size")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")

    p = add("figures", cmd_figures, "reproduce the 2014 paper's examples as pictures")
    p.add_argument("-o", "--output", type=Path, default=Path("renders") / "figures",
                   metavar="DIR", help="output folder")
    add_force_option(p)
    return parser
