"""The ``biogrowth`` command line (INTERFACE.md): ``run``, ``check``, ``scenes``."""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from pathlib import Path

from .errors import BiogrowthError, InvalidInputError


def _atomic_write(path: Path, write):
    """Write through a temporary file in the same folder, then rename (no partial outputs)."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


class Progress:
    """A one-line progress indication on stderr, shown once a run has lasted ~2 s."""

    def __init__(self, end_time, stream=sys.stderr, after=2.0):
        import time

        self.clock, self.start, self.end, self.stream, self.after = time.perf_counter, None, end_time, stream, after
        self.shown = False

    def __call__(self, sim):
        now = self.clock()
        self.start = self.start or now
        if now - self.start >= self.after:
            self.stream.write(f"\r  t = {sim.t:8.4g} / {self.end:g}  ({sim.steps} steps, {now - self.start:5.1f} s)")
            self.stream.flush()
            self.shown = True

    def close(self):
        if self.shown:
            self.stream.write("\n")


def cmd_run(args):
    from .plotting import plot_history
    from .scene import execute, load_scene

    scene = load_scene(args.scene)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    progress = Progress(scene.run.end_time)
    try:
        summary, history, sim, sc = execute(scene, progress)
    finally:
        progress.close()
    history.meta["output_times"] = list(sc.run.output_times)
    _atomic_write(out / "history.npz", history.save)
    _atomic_write(out / "history.csv", history.to_csv)
    _atomic_write(out / "growth.png", lambda p: plot_history(history, p, sc.name))
    _atomic_write(out / "summary.json", lambda p: Path(p).write_text(json.dumps(summary, indent=2)))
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
    return 0


def cmd_check(args):
    from .scene import load_scene

    sc = load_scene(args.scene)
    print(f"{sc.name}: valid ({len(sc.artery)} layer(s), end time {sc.run.end_time:g})")
    return 0


def cmd_figures(args):
    from .figures import FIGURES, make_figures

    names = args.only or None
    unknown = set(names or []) - set(FIGURES)
    if unknown:
        raise InvalidInputError(f"unknown figure(s) {sorted(unknown)}; known: {', '.join(FIGURES)}")
    make_figures(args.out, names)
    return 0


def cmd_scenes(args):
    from .scene import builtin_scenes

    print("\n".join(builtin_scenes()))
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="biogrowth",
        description="Nonlinear mechanics of arterial growth (Kumar & Yavari). SCENE is a YAML/JSON "
                    "scene file or the name of a built-in scene (see 'biogrowth scenes').")
    parser.add_argument("--debug", action="store_true", help="show the full traceback on errors")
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
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except BiogrowthError as err:
        if args.debug:
            raise
        print(f"biogrowth: error: {err}", file=sys.stderr)
        return 2 if isinstance(err, InvalidInputError) else 3


if __name__ == "__main__":
    sys.exit(main())
