"""Progress of long work (sweeps, figures, runs): a ``tqdm.auto`` bar, a widget in a notebook and
a line on stderr in a terminal, shown only once the work has taken ``DELAY_S`` seconds."""
from __future__ import annotations

import sys

#: a bar appears only after this long (quick work prints nothing)
DELAY_S = 2.0


def _bar_class():
    """``(class, in a notebook)``: tqdm's notebook bar where a notebook runs with ipywidgets,
    else its terminal bar."""
    from tqdm.auto import tqdm
    from tqdm.notebook import tqdm as notebook
    from tqdm.std import tqdm as plain

    if not issubclass(tqdm, notebook):
        return plain, False
    try:
        import ipywidgets  # noqa: F401 -- the notebook bar draws with it
    except ImportError:
        return plain, False
    return tqdm, True


def progress_bar(total, desc, enabled=None, unit="it", **kw):
    """A tqdm bar of ``total`` steps. ``enabled``: None shows it where someone watches (a notebook,
    or stderr on a terminal), True always, False never (``progress=False``, ``--no-progress``)."""
    cls, notebook = _bar_class()
    if enabled is None:
        try:
            enabled = notebook or sys.stderr.isatty()
        except (AttributeError, ValueError):
            enabled = False
    return cls(total=total, desc=desc, disable=not enabled, unit=unit, delay=DELAY_S, dynamic_ncols=True,
               leave=True, **kw)
