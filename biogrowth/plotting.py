"""Plots of a run (matplotlib is imported only here, lazily)."""
from __future__ import annotations


def plot_history(history, path, title=""):
    """Three panels: g at the inner/outer wall vs t, thickness vs t, hoop stress vs R at the outputs."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    t = history.t
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.8), constrained_layout=True)
    ax[0].plot(t, history["g"][:, 0], label="$R = R_i$")
    ax[0].plot(t, history["g"][:, -1], "--", label="$R = R_o$")
    ax[0].set(xlabel="time $t$ (-)", ylabel="growth factor $g$ (-)", title="growth")
    ax[0].legend()
    ax[1].plot(t, history["thickness"], label="wall")
    if len(history.layers) > 1:
        for name in history.layers:
            ax[1].plot(t, history["thickness:" + name], ":", label=name)
    ax[1].set(xlabel="time $t$ (-)", ylabel=r"thickness $\Delta r$ (mm)", title="wall thickness")
    ax[1].legend()
    times = history.meta.get("output_times") or [t[-1]]
    for tk in times:
        k = int(np.flatnonzero(t == tk)[-1]) if np.any(t == tk) else len(t) - 1
        ax[2].plot(history.R, history["sigma_tt"][k], marker=".", label=f"t = {tk:g}")
    ax[2].set(xlabel="referential radius $R$ (mm)", ylabel=r"hoop stress $\sigma_{\theta\theta}$ (kPa)",
              title="hoop stress")
    ax[2].legend()
    if title:
        fig.suptitle(title)
    fig.savefig(path, dpi=120)
    plt.close(fig)
