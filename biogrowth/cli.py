"""The ``biogrowth`` command line (INTERFACE.md): ``run``, ``check``, ``figures``, ``scenes``.

Exit codes: 0 success; 2 invalid input (scene, arguments, output folder); 3 no equilibrium or a
failed solve; 1 anything else (an I/O error, or a bug: rerun with ``--debug``); 130 interrupted.
Errors are one line on stderr; ``--debug`` adds the traceback (and shows warnings).

Outputs of ``run`` (docs/errors.md): every file is written to a temporary file in the output
folder and renamed into place, so a file present is complete. When a run starts, the outputs of
an earlier run in that folder are removed (``summary.json`` first), so the folder never mixes
two runs; ``summary.json`` is written last and only on success. A run that fails or is
interrupted saves the states accepted so far as ``history-partial.npz`` and
``history-partial.csv``.
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import traceback
import warnings
from pathlib import Path

from .errors import BiogrowthError, InvalidInputError, one_line
from .files import atomic_write

#: what a successful run writes, in the order written (summary.json last: it marks a complete run)
OUTPUTS = ("history.npz", "history.csv", "growth.png", "summary.json")
#: what a failed or interrupted run writes: the history so far
PARTIAL = ("history-partial.npz", "history-partial.csv")
EXIT_OK, EXIT_ERROR, EXIT_INVALID, EXIT_FAILED, EXIT_INTERRUPTED = 0, 1, 2, 3, 130


def _remove_outputs(out: Path):
    """Remove the outputs of an earlier run (summary.json first) and leftover temporary files."""
    for name in ("summary.json",) + OUTPUTS[:-1] + PARTIAL:
        (out / name).unlink(missing_ok=True)
    for name in OUTPUTS + PARTIAL:
        for tmp in out.glob(f".{name}.*"):
            tmp.unlink(missing_ok=True)


def _output_folder(text) -> Path:
    out = Path(text)
    if out.exists() and not out.is_dir():
        raise InvalidInputError(f"--out {str(out)!r} is a file, not a folder; choose another --out")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise InvalidInputError(f"--out {str(out)!r} cannot be created ({err.strerror}); "
                                "choose another --out") from None
    if not os.access(out, os.W_OK | os.X_OK):
        raise InvalidInputError(f"--out {str(out)!r} is not writable; choose another --out")
    return out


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


def _fail(out: Path, history, err):
    """A run stopped (failed or interrupted): no partial set of outputs, the history so far saved."""
    _remove_outputs(out)
    err.cli_note = _save_partial(out, history if history is not None else getattr(err, "history", None), err)


def _save_partial(out: Path, history, err) -> str:
    """Save the history of a failed run; returns a note for the error line ('' if nothing saved)."""
    if history is None or len(history) == 0:
        return "; nothing was recorded before it"
    try:
        t = getattr(err, "time", None)
        history.meta["failed"] = {"error": one_line(err) or type(err).__name__,
                                  "time": None if t is None else float(t)}
        atomic_write(out / PARTIAL[0], history.save)
        atomic_write(out / PARTIAL[1], history.to_csv)
    except Exception as save_err:                  # never hide the run's own error behind this one
        return f"; the history so far could not be saved ({type(save_err).__name__}: {one_line(save_err)})"
    return (f"; the history up to t = {float(history.t[-1]):g} ({len(history)} state{'s' if len(history) != 1 else ''}) is saved in "
            f"{out / PARTIAL[0]} and {PARTIAL[1]}")


def cmd_run(args):
    from .plotting import plot_history
    from .scene import execute, load_scene

    scene = load_scene(args.scene)
    out = _output_folder(args.out)
    _remove_outputs(out)
    history = None
    try:
        summary, history, sim, sc = execute(scene)
        history.meta["output_times"] = list(sc.run.output_times)
        atomic_write(out / "history.npz", history.save)
        atomic_write(out / "history.csv", history.to_csv)
        atomic_write(out / "growth.png", lambda p: plot_history(history, p, sc.name))
        text = json.dumps(summary, indent=2, allow_nan=False)
        atomic_write(out / "summary.json", lambda p: Path(p).write_text(text))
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
    print(f"wrote {out / 'summary.json'}, history.csv, history.npz, growth.png")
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
    make_figures(args.out, names)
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


def _on_sigterm(signum, frame):
    raise _Terminated()


def build_parser():
    parser = _Parser(
        prog="biogrowth",
        description="Nonlinear mechanics of arterial growth (Kumar & Yavari). SCENE is a YAML/JSON "
                    "scene file or the name of a built-in scene (see 'biogrowth scenes'). Exit codes: "
                    "0 success, 2 invalid input, 3 no equilibrium or failed solve, 1 other errors.")
    parser.add_argument("--debug", action="store_true", help="show the full traceback on errors, and warnings")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="run a scene; write summary.json, history.csv/.npz and growth.png")
    p.add_argument("scene")
    p.add_argument("--out", default="out", help="output folder (created if missing; default: out)")
    p.set_defaults(func=cmd_run)
    p = sub.add_parser("check", help="validate a scene without running it")
    p.add_argument("scene")
    p.set_defaults(func=cmd_check)
    p = sub.add_parser("figures", help="regenerate the paper's Figures 1-7 (PNG) from built-in scenes")
    p.add_argument("--out", default="figures", help="output folder (default: figures)")
    p.add_argument("--only", nargs="*", help="only these figures (e.g. fig1 fig4)")
    p.set_defaults(func=cmd_figures)
    p = sub.add_parser("scenes", help="list the built-in scenes")
    p.set_defaults(func=cmd_scenes)
    from .sweeps import add_sweep_command
    add_sweep_command(sub)
    return parser


def _interrupted(err, debug):
    if debug:
        traceback.print_exc()
    what = "terminated" if isinstance(err, _Terminated) else "interrupted"
    print(f"biogrowth: {what}{getattr(err, 'cli_note', '')}", file=sys.stderr)
    return EXIT_INTERRUPTED


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    except ValueError:                              # not the main thread: leave SIGTERM alone
        previous = None
    try:
        with warnings.catch_warnings():
            if not args.debug:
                warnings.simplefilter("ignore")      # stderr carries one line, the error, if any
            return args.func(args)
    except BiogrowthError as err:
        if args.debug:
            traceback.print_exc()
        print(f"biogrowth: error: {one_line(err)}{getattr(err, 'cli_note', '')}", file=sys.stderr)
        return EXIT_INVALID if isinstance(err, InvalidInputError) else EXIT_FAILED
    except KeyboardInterrupt as err:
        return _interrupted(err, args.debug)
    except OSError as err:
        if args.debug:
            traceback.print_exc()
        where = f" {err.filename}" if err.filename else ""
        print(f"biogrowth: error: cannot read or write{where}: {err.strerror or one_line(err)}", file=sys.stderr)
        return EXIT_ERROR
    except Exception as err:                        # a bug: say so in one line, traceback on request
        if _interruption(err) is not None:           # ... unless a signal arrived inside wrapping code
            return _interrupted(_interruption(err), args.debug)
        if args.debug:
            traceback.print_exc()
        print(f"biogrowth: internal error: {type(err).__name__}: {one_line(err)[:300]} (this is a bug; "
              "rerun with --debug for the traceback and report it)", file=sys.stderr)
        return EXIT_ERROR
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    sys.exit(main())
