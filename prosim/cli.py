"""`prosim ...`: thin commands over the public API."""
from __future__ import annotations

import argparse
import signal
import sys

import numpy as np

from . import bench, pictures, site
from .compare import compare
from .design.command import design
from .errors import ProsimError
from .files import npz_path, refuse_overwrite
from .formfactors import form_factors, get_method
from .helptext import main_epilog, run_epilog
from .interrupts import EXIT_STATUS, Terminated, stopping_on_signals
from .lessons import execute, lessons, write_runtimes, write_student_copies
from .patches import make_patches
from .quick import quick as quick_mode
from .render.preview import preview
from .render.views import check_picture
from .report import scene_summary
from .run import run
from .scene.loader import available_scenes, describe, load_scene


def _params(pairs, option: str = "-p"):
    """['a=1', 'b=x'] -> {'a': 1, 'b': 'x'} (numbers and booleans parsed); a name given
    twice, an empty name, or a number that is not finite is an error naming it."""
    out = {}
    for pair in pairs or []:
        key, equals, value = pair.partition("=")
        key = key.strip()
        if not equals or not key.isidentifier():
            raise ProsimError(f"{option} {pair!r} must look like name=value (a name such as "
                              "height, then =, then its value)")
        if key in out:
            raise ProsimError(f"{option} {key} is given twice; give it once")
        for cast in (int, float):
            try:
                value = cast(value)
                break
            except ValueError:
                pass
        else:
            value = {"true": True, "false": False}.get(value.lower(), value)
        if isinstance(value, float) and not np.isfinite(value):
            raise ProsimError(f"{option} {key}={value} is not a finite number; give a number "
                              "such as 1.5")
        out[key] = value
    return out


def _finite(option: str, value) -> None:
    if value is not None and value is not True and not np.isfinite(value):
        raise ProsimError(f"{option} is {value}; give a finite number")


def cmd_scenes(args):
    for name, path in available_scenes().items():
        print(f"{name:18s} {describe(path)}")


def _load(args):
    params = _params(args.param)
    if args.patch_size is not None and not (np.isfinite(args.patch_size) and args.patch_size > 0):
        raise ProsimError(f"--patch-size is {args.patch_size}; give a positive patch edge in "
                          "scene units")
    scene = load_scene(args.scene, **params)
    return scene, make_patches(scene, max_edge=args.patch_size)


def cmd_info(args):
    scene, patches = _load(args)
    print(scene_summary(scene, patches))


def cmd_preview(args):
    refuse_overwrite(args.output, args.force, "", "give another -o")
    check_picture((args.width, args.height))
    scene, patches = _load(args)
    preview(patches, scene.camera, args.output, size=(args.width, args.height))
    print(f"wrote {args.output} ({patches.n} patches)")


def cmd_formfactors(args):
    out = npz_path(args.output)                # the name it will be written under
    refuse_overwrite(out, args.force, "", "give another -o")
    method = get_method(args.method, **_params(args.knob, "-k"))     # before any work
    scene, patches = _load(args)
    F = form_factors(patches, method, progress=True)
    F.save(out)
    sums = F.row_sums()
    print(f"{scene.name}: {patches.n} patches, method {F.method} {F.parameters}")
    print(f"  {F.cost['seconds']:.2f} s; row sums {sums.min():.6f} .. {sums.max():.6f} "
          f"(closed scene: 1); reciprocity error {F.reciprocity_error():.2e}; "
          f"{int(np.count_nonzero(F.matrix))} non-zero entries")
    if F.back is not None:
        rows = int(np.count_nonzero(F.back.any(axis=1)))
        print(f"  transmission (back) factors for {rows} transmitting patches")
    if not get_method(args.method, **_params(args.knob, "-k")).handles_occlusion:
        print(f"  ({F.method} ignores occlusion: where something blocks the view, rows sum "
              "to more than 1)")
    print(f"wrote {out}")


def cmd_run(args):
    for option in ("patch_size", "adaptive", "budget", "accuracy", "hierarchical"):
        _finite("--" + option.replace("_", "-"), getattr(args, option))
    if (args.budget is not None or args.accuracy is not None) and (args.method or args.knob):
        raise ProsimError("--budget and --accuracy choose the method and its knobs: give them "
                          "without --method and -k")
    if args.criterion is not None and args.adaptive is None:
        raise ProsimError(f"--criterion {args.criterion} says how --adaptive refines: give "
                          "--adaptive too (with or without a threshold)")
    run(args.scene, args.out, method=args.method or "hemicube", solver=args.solver,
        patch_size=args.patch_size, params=_params(args.param), knobs=_params(args.knob, "-k"),
        force=args.force, adaptive=args.adaptive, budget=args.budget, accuracy=args.accuracy,
        export=args.export,
        criterion=args.criterion or "max", max_steps=args.max_steps,
        hierarchical=args.hierarchical)


def cmd_compare(args):
    if args.readme:
        bench.run("compare", quick=args.quick, readme=True)
        return
    compare(args.scene, args.out, patch_size=args.patch_size, params=_params(args.param),
            quick=args.quick or None, force=args.force)


def cmd_design(args):
    design(args.scene, args.out, parts=args.part, at_least=args.at_least,
           uniform=args.uniformity, vary=args.vary, lighten=args.lighten,
           algorithms=args.algorithm or ("SLSQP", "COBYLA"), resolution=args.resolution,
           force=args.force)


def cmd_lessons(args):
    if args.readme and (args.action != "run" or args.names or not quick_mode()):
        raise ProsimError("--readme writes every lesson's quick-mode runtime into "
                          "lessons/README.md: give it to 'run', with no names and "
                          "PROSIM_QUICK=1")
    if args.action == "copies":
        for path in write_student_copies(args.out or "lessons-student", force=args.force):
            print(f"wrote {path}")
        return
    if args.action == "build":
        pages = site.build(args.out or "lessons-site", args.names, force=args.force)
        print(f"wrote {len(pages)} pages; open {pages[0]}")
        return
    seconds = {}
    for lesson in lessons():
        if not args.names or any(name in lesson.stem for name in args.names):
            seconds[lesson.stem] = execute(lesson)
            print(f"{lesson.name}: {seconds[lesson.stem]:.1f} s", flush=True)
    if args.readme:
        print(f"wrote the runtimes into {write_runtimes(seconds)}")


def cmd_bench(args):
    bench.run(args.what, quick=args.quick, out=args.out, force=args.force,
              readme=args.readme)


def cmd_pictures(args):
    if args.list:
        for recipe in pictures.chosen(args.names):
            print(f"{recipe.name}: {', '.join(recipe.files)}\n    {recipe.how} "
                  f"(about {recipe.minutes:g} min)")
        return
    for path in pictures.make_pictures(args.names, args.out, force=args.force):
        print(f"wrote {path}")


def main(argv=None):
    parser = argparse.ArgumentParser(prog="prosim", description="The radiosity method: PROSIM.",
                                     epilog=main_epilog())
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("scenes", help="list the scenes, one line each").set_defaults(func=cmd_scenes)
    for name, func, text in (("info", cmd_info, "patches by material, area, power, mesh quality"),
                             ("preview", cmd_preview, "flat-shaded picture of where things are")):
        p = sub.add_parser(name, help=text)
        p.add_argument("scene", nargs="?", default="room", help="scene name or .py/.toml file")
        p.add_argument("--patch-size", type=float, default=None, help="target patch edge length")
        p.add_argument("-p", "--param", action="append", metavar="NAME=VALUE",
                       help="scene parameter (repeatable)")
        p.set_defaults(func=func)
        if name == "preview":
            p.add_argument("-o", "--output", default="preview.png")
            p.add_argument("--width", type=int, default=800)
            p.add_argument("--height", type=int, default=600)
            p.add_argument("--force", action="store_true", help="overwrite an existing picture")
    f = sub.add_parser("formfactors", help="compute a scene's form-factor matrix into a .npz")
    f.add_argument("scene", nargs="?", default="room", help="scene name or .py/.toml file")
    f.add_argument("--method", default="hemicube", help="form-factor method (registry name)")
    f.add_argument("-k", "--knob", action="append", metavar="NAME=VALUE",
                   help="method parameter (repeatable)")
    f.add_argument("--patch-size", type=float, default=None, help="target patch edge length")
    f.add_argument("-p", "--param", action="append", metavar="NAME=VALUE",
                   help="scene parameter (repeatable)")
    f.add_argument("-o", "--output", default="formfactors.npz",
                   help="the .npz to write (.npz is added when the name lacks it)")
    f.add_argument("--force", action="store_true", help="overwrite an existing output file")
    f.set_defaults(func=cmd_formfactors)
    r = sub.add_parser("run", help="the whole job: mesh, form factors, solve, pictures, report",
                       epilog=run_epilog(), formatter_class=argparse.RawDescriptionHelpFormatter)
    r.add_argument("scene", nargs="?", default="room", help="scene name or .py/.toml file")
    r.add_argument("--method", default=None,
                   help="form-factor method (registry name; default hemicube)")
    r.add_argument("-k", "--knob", action="append", metavar="NAME=VALUE",
                   help="method parameter (repeatable)")
    r.add_argument("--solver", default="auto", help="solver name, or auto")
    r.add_argument("--max-steps", type=int, default=10_000,
                   help="steps the solver may take (default 10000); progressive prints how "
                        "many it may need")
    r.add_argument("--patch-size", type=float, default=None, help="target patch edge length")
    r.add_argument("-p", "--param", action="append", metavar="NAME=VALUE",
                   help="scene parameter (repeatable)")
    r.add_argument("--out", default=None, help="output folder (default prosim-out/SCENE)")
    r.add_argument("--force", action="store_true", help="overwrite an earlier run in --out")
    r.add_argument("--adaptive", type=float, nargs="?", const=True, default=None,
                   metavar="THRESHOLD", help="substructure and refine where the light changes "
                   "by more than THRESHOLD of white (default 0.1 for --criterion max, 1e-3 "
                   "for rms)")
    r.add_argument("--hierarchical", type=float, nargs="?", const=True, default=None,
                   metavar="EPS", help="hierarchical radiosity with clustering: links between "
                   "nodes and clusters instead of a matrix, refined while a link carries more "
                   "than EPS of the emitted power (default: prosim.hierarchical's)")
    r.add_argument("--criterion", choices=["max", "rms"], default=None,
                   help="with --adaptive: keep the worst change between neighbouring "
                   "elements under THRESHOLD (max, the default), or each element's share of "
                   "the RMS error (rms)")
    r.add_argument("--export", default="", metavar="FORMATS",
                   help="also write the solution as solution.FORMAT for other viewers, "
                   "comma-separated: ply, glb (glTF), vtp (ParaView), obj")
    trade = r.add_mutually_exclusive_group()
    trade.add_argument("--budget", type=float, default=None, metavar="SECONDS",
                       help="choose the form-factor method and knobs predicted most accurate "
                       "within SECONDS (from the measured trade, see prosim compare)")
    trade.add_argument("--accuracy", type=float, default=None, metavar="TOL",
                       help="choose the fastest setting whose RMS radiosity error was <= TOL")
    r.set_defaults(func=cmd_run)
    c = sub.add_parser("compare", help="every method's knobs and every solver's tolerances "
                       "against a reference: error against time, the Pareto front")
    c.add_argument("scene", nargs="?", default="room", help="scene name or .py/.toml file")
    c.add_argument("--patch-size", type=float, default=None, help="target patch edge length")
    c.add_argument("-p", "--param", action="append", metavar="NAME=VALUE",
                   help="scene parameter (repeatable)")
    c.add_argument("--out", default=None, help="output folder (default prosim-out/compare-SCENE)")
    c.add_argument("--quick", action="store_true", help="fewer, cheaper settings")
    c.add_argument("--force", action="store_true", help="overwrite an earlier comparison")
    c.add_argument("--readme", action="store_true", help="compare room and cube_in_cube at "
                   "full settings and write their fronts' table into README.md")
    c.set_defaults(func=cmd_compare)
    d = sub.add_parser("design", help="luminaire brightness (and wall lightness) for a target "
                       "illuminance and uniformity with the least light (jax + nlopt)")
    d.add_argument("scene", nargs="?", default="room", help="scene name or .py/.toml file")
    d.add_argument("--part", action="append", metavar="NAME=MATERIAL[,up|down][,z=LO:HI]",
                   help="name a part (repeatable)", default=[])
    d.add_argument("--at-least", action="append", metavar="PART=LUX", default=[],
                   help="least mean illuminance on a part")
    d.add_argument("--uniformity", action="append", metavar="PART=RATIO", default=[],
                   help="least min / mean illuminance on a part")
    d.add_argument("--vary", action="append", metavar="MATERIAL", default=[],
                   help="an emitting material whose brightness may change (repeatable)")
    d.add_argument("--lighten", action="append", metavar="MATERIAL", default=[],
                   help="a material whose reflectance may change (repeatable)")
    d.add_argument("--algorithm", action="append", choices=["SLSQP", "CCSAQ", "MMA", "COBYLA"],
                   help="nlopt algorithm (repeatable; default SLSQP and COBYLA, compared)")
    d.add_argument("--resolution", type=int, default=32, help="hemicube resolution")
    d.add_argument("--out", default=None, help="output folder (default prosim-out/design-SCENE)")
    d.add_argument("--force", action="store_true", help="overwrite an earlier design")
    d.set_defaults(func=cmd_design)
    lesson = sub.add_parser("lessons", help="run the lessons, write student copies, or build "
                            "the course site")
    lesson.add_argument("action", choices=["run", "copies", "build"],
                        help="run: execute them (a failing cell stops with its traceback); "
                        "copies: student copies, solutions taken out, into --out; "
                        "build: run them and write the course as a static HTML site into "
                        "--out (open its index.html; it fetches nothing from elsewhere)")
    lesson.add_argument("names", nargs="*", help="only the lessons whose names hold these")
    lesson.add_argument("--out", default=None, help="folder for student copies (default "
                        "lessons-student) or the site (default lessons-site)")
    lesson.add_argument("--force", action="store_true", help="overwrite earlier copies or site")
    lesson.add_argument("--readme", action="store_true", help="run: write each lesson's "
                        "runtime into lessons/README.md (with PROSIM_QUICK=1, every lesson)")
    lesson.set_defaults(func=cmd_lessons)
    b = sub.add_parser("bench", help="benchmarks that print figures (with no name: all of "
                       "them, into bench.json and plots)")
    b.add_argument("what", nargs="?", default="all",
                   choices=["all", "scenes", "formfactors", "solvers", "adaptive", "scaling",
                            "peers", "hierarchical", "viewfactors"],
                   help="one bench, or all of them (the default): then also OUT/bench.json "
                   "with the machine's details, and plots")
    b.add_argument("--quick", action="store_true", help="smaller cases, fewer repeats")
    b.add_argument("--out", default="prosim-bench", help="folder for bench.json and the plots")
    b.add_argument("--force", action="store_true", help="overwrite an earlier bench.json")
    b.add_argument("--readme", action="store_true", help="write the bench's tables into "
                   "README.md from this run (full size, or the settings the README names; "
                   "the README marks where)")
    b.set_defaults(func=cmd_bench)
    pic = sub.add_parser("pictures", help="make the README's pictures (docs/) again, each by "
                         "its recipe, keeping what it printed (docs/pictures/NAME.txt)")
    pic.add_argument("names", nargs="*", help="only these recipes (or, for a name that is "
                     "no recipe's, those whose names hold it)")
    pic.add_argument("--out", default=str(pictures.DOCS), help="folder (default docs/)")
    pic.add_argument("--force", action="store_true", help="replace pictures already there")
    pic.add_argument("--list", action="store_true", help="say what each recipe makes and how")
    pic.set_defaults(func=cmd_pictures)
    args = parser.parse_args(argv)
    try:
        with stopping_on_signals():
            args.func(args)
    except ProsimError as exc:
        print(f"prosim: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("prosim: interrupted; files written before are as they were", file=sys.stderr)
        return EXIT_STATUS[signal.SIGINT]
    except Terminated as exc:
        print("prosim: terminated; files written before are as they were", file=sys.stderr)
        return exc.code
    return 0


if __name__ == "__main__":
    sys.exit(main())
