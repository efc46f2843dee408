"""The ``biogrowth`` command line (INTERFACE.md): ``run``, ``check``, ``figures``, ``scenes``, ``sweep``,
``continue``.

Exit codes: 0 success; 2 invalid input (scene, arguments, output folder); 3 no equilibrium or a
failed solve; 1 anything else (an I/O error, or a bug: rerun with ``--debug``); 130 interrupted.
Errors are one line on stderr; ``--debug`` adds the traceback (and shows warnings).

Outputs of ``run`` (docs/errors.md): the output folder is written by one command at a time (a
second one is refused), and biogrowth removes only files it wrote there (a record of them is
kept in the folder); every file is written to a temporary file in the folder and renamed into
place, so a file present is complete. When a run starts, the outputs of an earlier run in that
folder are removed (``summary.json`` first), so the folder never mixes two runs;
``summary.json`` is written last and only on success. A run that fails or is interrupted saves
the states accepted so far as ``history-partial.npz`` and ``history-partial.csv``; a second
Ctrl-C or SIGTERM does not interrupt that.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import re
import signal
import sys
import traceback
import warnings
from pathlib import Path

from .errors import BiogrowthError, InvalidInputError, integer_text, one_line, short_repr
from .files import OutputFolder

#: what a successful run writes, in the order written (summary.json last: it marks a complete run)
OUTPUTS = ("history.npz", "history.csv", "growth.png", "summary.json")
#: what a failed or interrupted run writes: the history so far
PARTIAL = ("history-partial.npz", "history-partial.csv")
#: what a run removes when it starts (summary.json first: it marks a complete run)
REMOVED = ("summary.json",) + OUTPUTS[:-1] + PARTIAL
EXIT_OK, EXIT_ERROR, EXIT_INVALID, EXIT_FAILED, EXIT_INTERRUPTED = 0, 1, 2, 3, 130
SCENE_HELP = "a YAML or JSON scene file, or the name of a built-in scene (see 'biogrowth scenes')"


def _interruption(err):
    """The KeyboardInterrupt behind ``err``, if a signal arrived inside code that wraps exceptions
    (e.g. a class body being created while matplotlib imports), else None."""
    seen = set()
    while err is not None and id(err) not in seen:
        if isinstance(err, KeyboardInterrupt):
            return err
        seen.add(id(err))
        err = err.__cause__ or err.__context__
    return None


def _fail(out: OutputFolder, history, err):
    """A run stopped (failed or interrupted): no partial set of outputs, the history so far saved."""
    out.clear()
    err.cli_note = _save_partial(out, history if history is not None else getattr(err, "history", None), err)


def _save_partial(out: OutputFolder, history, err) -> str:
    """Save the history of a failed run; returns a note for the error line ('' if nothing saved)."""
    if history is None or len(history) == 0:
        return "; nothing was recorded before it"
    try:
        t = getattr(err, "time", None)
        history.meta["failed"] = {"error": one_line(err) or type(err).__name__,
                                  "time": None if t is None else float(t)}
        out.write(PARTIAL[0], history.save)
        out.write(PARTIAL[1], history.to_csv)
    except Exception as save_err:                  # never hide the run's own error behind this one
        return f"; the history so far could not be saved ({type(save_err).__name__}: {one_line(save_err)})"
    return (f"; the history up to t = {float(history.t[-1]):g} ({len(history)} state{'s' if len(history) != 1 else ''}) is saved in "
            f"{out.path / PARTIAL[0]} and {PARTIAL[1]}")


def cmd_run(args):
    from matplotlib.figure import Figure     # drawn without pyplot: no backend, no window

    from .plotting import plot_history
    from .progress import progress_bar
    from .scene import execute, load_scene

    scene = load_scene(args.scene)
    with OutputFolder(args.out, REMOVED) as out:
        out.clear()
        history = None
        try:
            with progress_bar(scene.run.end_time, scene.name, args.progress, unit="time", unit_scale=True) as bar:
                summary, history, sim, sc = execute(scene, progress=lambda sim: bar.update(sim.t - bar.n))
            history.meta["output_times"] = list(sc.run.output_times)
            out.write("history.npz", history.save)
            out.write("history.csv", history.to_csv)
            out.write("growth.png", lambda p: plot_history(history, Figure(), sc.name).savefig(p, dpi=120))
            text = json.dumps(summary, indent=2, allow_nan=False)
            out.write("summary.json", lambda p: Path(p).write_text(text))
        except Exception as err:
            stop = err if isinstance(err, BiogrowthError) else _interruption(err)
            if stop is None:
                raise
            _fail(out, history, stop)
            raise stop from None
        except KeyboardInterrupt as err:
            _fail(out, history, err)
            raise
    print(f"{sc.name}: {sim.steps} steps in {sim.wall_time:.2f} s ({sim.method}, rtol {sim.rtol:g}, "
          f"nodes per layer {sim.model.nodes_per_layer})")
    for row in summary["outputs"]:
        print(f"  t = {row['t']:6g}  r_i = {row['r_i']:.5f} mm  thickness = {row['thickness']:.5f} mm  "
              f"g_inner = {row['g_inner']:.5f}  g_outer = {row['g_outer']:.5f}  "
              f"hoop_inner = {row['hoop_inner']:.3f} kPa")
    if "steady_state" in summary:
        ss = summary["steady_state"]
        print(f"  steady state: thickness = {ss['thickness']:.5f} mm  g_inner = {ss['g_inner']:.5f}  "
              f"g_outer = {ss['g_outer']:.5f}")
    print(f"wrote {out.path / 'summary.json'}, history.csv, history.npz, growth.png")
    return EXIT_OK


def cmd_check(args):
    from .scene import load_scene

    sc = load_scene(args.scene)
    print(f"{sc.name}: valid ({len(sc.artery)} layer(s), end time {sc.run.end_time:g})")
    return EXIT_OK


def cmd_figures(args):
    from .figures import FIGURES, make_figures

    names = args.only or None
    unknown = set(names or []) - set(FIGURES)
    if unknown:
        raise InvalidInputError(f"unknown figure(s) {sorted(unknown)}; known: {', '.join(FIGURES)}")
    with OutputFolder(args.out) as out:
        make_figures(out.path, names, progress=args.progress)
    return EXIT_OK


def cmd_scenes(args):
    from .scene import builtin_scenes

    print("\n".join(builtin_scenes()))
    return EXIT_OK


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit 2, like any invalid input)."""

    def error(self, message):
        self.exit(EXIT_INVALID, f"biogrowth: error: {one_line(message)} (see '{self.prog} --help')\n")


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so that temporary files are removed and the history saved."""


class _Stop:
    """The handler of SIGINT and SIGTERM while a command runs: the first signal stops it (a
    KeyboardInterrupt, :class:`_Terminated` for SIGTERM); the ones after it are held back, so that
    the clean-up they interrupted -- removing temporary files, saving the history -- finishes and
    says what it saved. The process exits right after (130)."""

    def __init__(self):
        self.stopping = False

    def __call__(self, signum, frame):
        if self.stopping:
            return
        self.stopping = True
        raise _Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()


def _install(handler):
    """``handler`` for SIGINT and SIGTERM; returns the previous ones (None off the main thread)."""
    try:
        return {sig: signal.signal(sig, handler) for sig in (signal.SIGINT, signal.SIGTERM)}
    except ValueError:                              # not the main thread: leave the signals alone
        return None


def build_parser():
    parser = _Parser(
        prog="biogrowth",
        description="Nonlinear mechanics of arterial growth (Kumar & Yavari). SCENE is a YAML/JSON "
                    "scene file or the name of a built-in scene (see 'biogrowth scenes'). Exit codes: "
                    "0 success, 2 invalid input, 3 no equilibrium or failed solve, 1 other errors.")
    from . import __version__

    parser.add_argument("--version", action="version", version=f"biogrowth {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the full traceback on errors, and warnings")
    parser.add_argument("--no-progress", dest="progress", action="store_const", const=False, default=None,
                        help="no progress bars (by default one appears on a terminal when work takes over 2 s)")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="run a scene; write summary.json, history.csv/.npz and growth.png")
    p.add_argument("scene", help=SCENE_HELP)
    p.add_argument("--out", default="out", help="output folder (created if missing; default: out)")
    p.set_defaults(func=cmd_run)
    p = sub.add_parser("check", help="validate a scene without running it")
    p.add_argument("scene", help=SCENE_HELP)
    p.set_defaults(func=cmd_check)
    p = sub.add_parser("figures", help="regenerate the paper's Figures 1-7 (PNG) from built-in scenes")
    p.add_argument("--out", default="figures", help="output folder (default: figures)")
    p.add_argument("--only", nargs="*", help="only these figures (e.g. fig1 fig4)")
    p.set_defaults(func=cmd_figures)
    p = sub.add_parser("scenes", help="list the built-in scenes")
    p.set_defaults(func=cmd_scenes)
    add_sweep_command(sub)
    add_continue_command(sub)
    return parser


# ---------------------------------------------------------------------------- sweep
def _parse_value(text: str):
    text = text.strip()
    if re.fullmatch(r"[-+]?\d+", text):
        try:
            return integer_text(text)
        except ValueError as err:
            raise InvalidInputError(f"a parameter value {short_repr(text, 40)}: {err}") from None
    try:
        x = float(text)
    except ValueError:
        low = text.lower()
        if low in ("true", "false"):
            return low == "true"
        return text
    if not math.isfinite(x):
        raise InvalidInputError(f"a parameter value must be finite; got {text!r}")
    return x


def _parse_assignment(text: str, flag: str):
    name, sep, values = text.partition("=")
    if not sep or not name.strip() or not values.strip():
        raise InvalidInputError(f"{flag} takes KEY=VALUE[,VALUE...]; got {text!r}")
    return name.strip(), values


def parse_params(specs, lhs=None, seed=0):
    """The grid (or, with ``lhs = n``, the samples) of ``--param`` texts ``KEY=V1,V2`` / ``KEY=LO:HI``."""
    if lhs is None:
        grid = {}
        for spec in specs:
            name, values = _parse_assignment(spec, "--param")
            items = [v for v in values.split(",") if v.strip()]
            if not items:
                raise InvalidInputError(f"--param {name} has no values")
            grid[name] = [_parse_value(v) for v in items]
        return grid
    bounds, log = {}, []
    for spec in specs:
        name, values = _parse_assignment(spec, "--param")
        text = values.strip()
        if text.startswith("log:"):
            log.append(name)
            text = text[4:]
        lo, sep, hi = text.partition(":")
        if not sep:
            raise InvalidInputError(f"with --lhs, --param takes KEY=LO:HI (or KEY=log:LO:HI); got {spec!r}")
        a, b = _parse_value(lo), _parse_value(hi)
        if isinstance(a, (str, bool)) or isinstance(b, (str, bool)):
            raise InvalidInputError(f"--param {name}: bounds must be numbers; got {values!r}")
        bounds[name] = (a, b)
    from .studies.designs import latin_hypercube

    return latin_hypercube(bounds, lhs, seed, log=log)


def cmd_sweep(args):
    """``biogrowth sweep``: run, write OUT/sweep.csv and sweep.jsonl, print the table (exit 0)."""
    grid = parse_params(args.param, args.lhs, args.seed)
    overrides = {}
    for spec in args.set or []:
        name, value = _parse_assignment(spec, "--set")
        items = [_parse_value(v) for v in value.split(",") if v.strip()]
        overrides[name] = items if "," in value else items[0]
    out = Path(args.out)
    if args.workers is not None and args.workers < 1:
        raise InvalidInputError(f"--workers must be >= 1; got {args.workers}")
    if args.batch_size is not None and args.batch_size < 1:
        raise InvalidInputError(f"--batch-size must be >= 1; got {args.batch_size}")
    executor = "thread" if args.threads else None
    from .studies.results import CSV, JSONL
    from .studies.sweeps import sweep

    result = sweep(args.scene, grid, executor=executor, out=out, resume=args.resume, workers=args.workers,
                   overrides=overrides, sensitivities=args.sensitivities, batch_size=args.batch_size,
                   progress=args.progress)
    print(format_table(result))
    failed = len(result.failed)
    print(f"{len(result)} variant(s), {len(result) - result.skipped} run now, {result.skipped} from {out / JSONL}"
          f"{f', {failed} failed' if failed else ''}; wrote {out / CSV} and {out / JSONL}")
    return 0


def format_table(result, limit=40) -> str:
    """The parameters, status and the last output time's thickness and g at the lumen, as text."""
    if not result.rows:
        return "(no variants)"
    shown = result.parameters + ["status"] + result.headline()
    lines = ["  ".join(f"{c:>14}" for c in shown)]
    for row in result.rows[:limit]:
        cells = []
        for c in shown:
            v = row.get(c)
            cells.append(f"{v:14.6g}" if isinstance(v, float) else f"{'' if v is None else str(v):>14}")
        line = "  ".join(cells)
        if row.get("status") != "ok":
            line += f"  {str(row.get('error', ''))[:100]}"
        lines.append(line)
    if len(result.rows) > limit:
        lines.append(f"... {len(result.rows) - limit} more rows in the CSV")
    return "\n".join(lines)


def add_sweep_command(subparsers):
    """Register ``biogrowth sweep SCENE --param KEY=V1,V2,... --out DIR --workers N`` (and its handler)."""
    from .studies.tasks import BATCH_SIZE, MIN_TASKS

    p = subparsers.add_parser(
        "sweep", help="run a scene over a grid (or Latin-hypercube samples) of parameters; write sweep.csv",
        description="Run SCENE for every combination of the --param values (or --lhs N Latin-hypercube "
                    "samples of their ranges). KEY is a dotted scene path (layers.0.elastic.k2), a short name "
                    "applied to every layer (k2, kappa_g, K, mu, k1) or a derived parameter (fiber_angle, "
                    "dp0_fraction). Each finished task is appended to OUT/sweep.jsonl at once; run again "
                    "to resume. Failing variants are rows with status 'failed'. Variants of one shape run "
                    "together, vectorised (--batch-size).")
    p.add_argument("scene", help="the base scene: " + SCENE_HELP)
    p.add_argument("--param", action="append", required=True, metavar="KEY=V1,V2,...",
                   help="a swept parameter and its values (repeatable; with --lhs: KEY=LO:HI or KEY=log:LO:HI)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a value set in every variant, e.g. run.end_time=11 (repeatable)")
    p.add_argument("--lhs", type=int, metavar="N", help="N Latin-hypercube samples of the --param ranges")
    p.add_argument("--seed", type=int, default=0, help="seed of the --lhs samples (default 0)")
    p.add_argument("--out", default="sweep", help="output folder (default: sweep)")
    p.add_argument("--workers", type=int, default=None,
                   help="processes (default: the CPUs this process may use; 1: no pool)")
    p.add_argument("--threads", action="store_true", help="use threads instead of processes")
    p.add_argument("--batch-size", type=int, default=None, metavar="N",
                   help=f"N variants per task, run together as one vectorised batch (default: up to {BATCH_SIZE}, and "
                        f"at least {MIN_TASKS} tasks; 1: each alone)")
    p.add_argument("--sensitivities", action="store_true",
                   help="add d log(output) / d log(parameter) columns (2 more runs per variant and parameter)")
    p.add_argument("--no-resume", dest="resume", action="store_false",
                   help="run every variant again (default: skip the ones in OUT/sweep.jsonl)")
    p.set_defaults(func=cmd_sweep)
    return p


# ---------------------------------------------------------------------------- continue
#: what ``biogrowth continue`` writes (branch.json last: it marks a complete branch)
BRANCH_OUTPUTS = ("branch.csv", "branch.png", "branch.json")


def cmd_continue(args):
    """``biogrowth continue``: follow the grown steady states in one parameter (MODEL.md §13); write
    OUT/branch.csv, branch.png (the bifurcation diagram) and branch.json (folds, escape, status)."""
    import matplotlib
    matplotlib.use("Agg")                           # the command line writes files; it picks the backend
    import matplotlib.pyplot as plt

    from .studies.continuation import continuation

    values = args.to if args.start is None else (args.start, args.to)
    with OutputFolder(args.out, BRANCH_OUTPUTS) as out:
        out.clear()
        branch = continuation(args.scene, args.parameter, values, max_points=args.max_points, step=args.step,
                              max_step=args.max_step, progress=args.progress)
        out.write("branch.csv", branch.to_csv)
        fig = branch.plot()
        out.write("branch.png", lambda p: fig.savefig(p, dpi=110))
        plt.close(fig)
        text = json.dumps({"scene": str(args.scene), **branch.summary()}, indent=2, allow_nan=False)
        out.write("branch.json", lambda p: Path(p).write_text(text))
    print(f"{branch.parameter}: {len(branch)} steady states from {branch.values[0]:.6g} to {branch.values[-1]:.6g}; "
          f"{branch.status}")
    for f in branch.folds:
        print(f"  fold at {branch.parameter} = {f['parameter']:.8g}: r_i = {f['r_i']:.5g} mm, g_inner = "
              f"{f['g_inner']:.5g}; past it the steady states are unstable")
    if branch.escape is not None:
        print(f"  the branch escapes near {branch.parameter} = {branch.escape:.6g} (r_i without bound, no fold)")
    print(f"wrote {out.path / 'branch.csv'}, branch.png, branch.json")
    return EXIT_OK


def add_continue_command(subparsers):
    p = subparsers.add_parser("continue", help="follow the grown steady states in one parameter: stability, folds "
                                               "(branch.csv, branch.png, branch.json)")
    p.add_argument("scene", help="a scene file or a built-in scene name")
    p.add_argument("--parameter", required=True, metavar="NAME",
                   help="named as a sweep names it: a dotted path (layers.0.growth_energy.kappa_g), a short name "
                        "(kappa_g, k2), or dp0_fraction, fiber_angle, feedback_exponent")
    p.add_argument("--to", required=True, type=float, metavar="VALUE", help="the end of the range")
    p.add_argument("--from", dest="start", type=float, default=None, metavar="VALUE",
                   help="the start of the range (default: the scene's own value)")
    p.add_argument("--out", default="branch", help="output folder (default: branch)")
    p.add_argument("--max-points", type=int, default=500, metavar="N", help="at most N points (default 500)")
    p.add_argument("--step", type=float, default=None, help="first step, as a fraction of the range (default 0.02)")
    p.add_argument("--max-step", type=float, default=None, help="largest step, as a fraction of the range "
                                                                "(default 0.05)")
    p.set_defaults(func=cmd_continue)
    return p


def _interrupted(err, debug):
    if debug:
        traceback.print_exc()
    what = "terminated" if isinstance(err, _Terminated) else "interrupted"
    print(f"biogrowth: {what}{getattr(err, 'cli_note', '')}", file=sys.stderr)
    return EXIT_INTERRUPTED


def main(argv=None):
    """Run a command; returns the exit code.

    SIGINT and SIGTERM are handled first (:class:`_Stop`): the imports below take a second or more
    (numpy, scipy, pydantic, matplotlib). Given ``argv`` (a call from Python) the previous handlers
    are restored at the end; without it (the process's own command line) both signals are ignored
    from the moment the command is done until the process exits, so that its exit code stands (the
    interpreter's shutdown resets a Python handler to the default, which a late SIGTERM would
    turn into -15, but keeps an ignored signal ignored).
    """
    stop = _Stop()
    previous = _install(stop)
    debug = "--debug" in (sys.argv[1:] if argv is None else argv)
    try:
        args = build_parser().parse_args(argv)
        debug = args.debug
        with warnings.catch_warnings():
            if not args.debug:
                warnings.simplefilter("ignore")      # stderr carries one line, the error, if any
            return args.func(args)
    except BiogrowthError as err:
        if debug:
            traceback.print_exc()
        print(f"biogrowth: error: {one_line(err)}{getattr(err, 'cli_note', '')}", file=sys.stderr)
        return EXIT_INVALID if isinstance(err, InvalidInputError) else EXIT_FAILED
    except KeyboardInterrupt as err:
        return _interrupted(err, debug)
    except OSError as err:
        if debug:
            traceback.print_exc()
        where = f" {err.filename}" if err.filename else ""
        print(f"biogrowth: error: cannot read or write{where}: {err.strerror or one_line(err)}", file=sys.stderr)
        return EXIT_ERROR
    except Exception as err:                        # a bug: say so in one line, traceback on request
        if _interruption(err) is not None:           # ... unless a signal arrived inside wrapping code
            return _interrupted(_interruption(err), debug)
        if debug:
            traceback.print_exc()
        print(f"biogrowth: internal error: {type(err).__name__}: {one_line(err)[:300]} (this is a bug; "
              "rerun with --debug for the traceback and report it)", file=sys.stderr)
        return EXIT_ERROR
    finally:
        stop.stopping = True                          # done: a signal from now on changes nothing
        if previous is not None:
            for sig, handler in previous.items():
                signal.signal(sig, handler if argv is not None else signal.SIG_IGN)


if __name__ == "__main__":
    sys.exit(main())
