"""An interactive explorer for a notebook: sliders for the pressure step, ``kappa_g``, the fibre
angle and ``k2`` redraw the growth history and the hoop stress through the wall.

``Explorer(scene).widget()`` is what a notebook shows (ipywidgets, ``pip install
"biogrowth[notebook]"``); :meth:`Explorer.update` is what every slider calls, and can be called
directly (it runs the variant and redraws, in well under a second at the explorer's resolution).
Parameters are named as a sweep names them (:mod:`biogrowth.studies.parameters`).
"""
from __future__ import annotations

import numpy as np

from .errors import BiogrowthError
from .plotting import new_figure, plot_profiles, plot_time

#: the sliders: parameter -> (label, lowest, highest, step, logarithmic)
SLIDERS = {"dp0_fraction": ("pressure step Δp/p0", 0.0, 0.5, 0.05, False),
           "kappa_g": ("κ_g (kPa)", 0.1, 100.0, 0.1, True),
           "fiber_angle": ("fibre angle (°)", 0.0, 90.0, 1.0, False),
           "k2": ("k2 (-)", 0.01, 2.0, 0.01, True)}
#: a quick resolution: each redraw is one run of the variant
QUICK = {"run.nodes_per_layer": 6, "run.rtol": 1e-4, "run.steady_state": False}


class Explorer:
    """Sliders over the parameters of ``scene`` (a built-in name, a file or a mapping with an HGO
    layer) and a figure: ``g`` at the faces against time, the hoop stress at the output times."""

    def __init__(self, scene="media-hgo-kg0.001", fig=None, **values):
        from .studies.parameters import apply_parameters, base_dict

        self.base = apply_parameters(base_dict(scene), QUICK)
        self.values = {name: values.get(name, self._start(name)) for name in SLIDERS}
        if fig is None:
            from matplotlib.figure import Figure       # shown in the widget only, not by pyplot too
            fig = Figure()
        self.fig = new_figure(fig, (11, 4))
        self.axes = self.fig.subplots(1, 2)
        self.message = ""
        self.history = None
        self._controls = None
        self.update()

    def _start(self, name):
        """A slider's first value: the base scene's (the paper's step 0.25 for the pressure step)."""
        if name == "dp0_fraction":
            return 0.25
        layer = self.base["layers"][0]
        if name == "fiber_angle":
            return abs(float(layer["elastic"]["fiber_angles"][0]))
        return float(layer["growth_energy" if name == "kappa_g" else "elastic"][name])

    def update(self, **values):
        """Run the variant with ``values`` (name -> value) changed and redraw; returns its History
        (None when it fails: the figure then says why, and keeps the last good curves)."""
        from .scene import execute
        from .studies.parameters import apply_parameters

        self.values.update(values)
        try:
            _, history, _, _ = execute(apply_parameters(self.base, self.values))
        except BiogrowthError as err:
            self.message = f"{type(err).__name__}: {err}"
            self.fig.suptitle(self.message[:120], fontsize=8, color="C3")
            self._show()
            return None
        self.history, self.message = history, ""
        for ax in self.axes:
            ax.clear()
        for cax in self.fig.axes[2:]:                  # the colour bar of the last draw
            cax.remove()
        plot_time(history, ["g_inner", "g_outer"], ax=self.axes[0])
        plot_profiles(history, "sigma_tt", ax=self.axes[1])
        self.axes[0].set_title("growth at the faces of the wall", fontsize=10)
        self.axes[1].set_title("hoop stress through the wall", fontsize=10)
        self.fig.suptitle(", ".join(f"{k} = {v:g}" for k, v in self.values.items()), fontsize=9)
        self._show()
        return history

    # ------------------------------------------------------------------ widgets
    def sliders(self) -> dict:
        """The slider of each parameter (ipywidgets), each calling :meth:`update` when moved."""
        import ipywidgets as widgets

        if self._controls is None:
            self._controls = {}
            for name, (text, lo, hi, step, log) in SLIDERS.items():
                if log:
                    slider = widgets.FloatLogSlider(value=self.values[name], base=10, min=np.log10(lo),
                                                    max=np.log10(hi), step=0.05, description=text,
                                                    continuous_update=False)
                else:
                    slider = widgets.FloatSlider(value=self.values[name], min=lo, max=hi, step=step,
                                                 description=text, continuous_update=False)
                slider.style.description_width = "initial"
                slider.observe(lambda change, name=name: self.update(**{name: change["new"]}), names="value")
                self._controls[name] = slider
            self._output = widgets.Output()
        return self._controls

    def widget(self):
        """The sliders above the figure, to show as a notebook cell's result."""
        import ipywidgets as widgets

        controls = self.sliders()
        self._show()
        return widgets.VBox([widgets.HBox(list(controls.values())[:2]), widgets.HBox(list(controls.values())[2:]),
                             self._output])

    def image(self):
        """The figure as a PNG image for a notebook (drawn here, whatever the backend)."""
        import io

        from IPython.display import Image

        buf = io.BytesIO()
        self.fig.savefig(buf, format="png", dpi=90)
        return Image(data=buf.getvalue(), format="png")

    def _show(self):
        output = getattr(self, "_output", None)
        if output is None:
            return
        from IPython.display import display

        with output:
            output.clear_output(wait=True)
            display(self.image())
