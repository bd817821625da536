"""The design explorer: sliders on a problem's design, live views, optimise from here.

- :mod:`~mountopt.explorer.state`: the logic (controls -> vehicle -> numbers), no widgets;
- :mod:`~mountopt.explorer.app`: the ipywidgets app on it (imported on call: ipywidgets
  is the optional extra ``mountopt[explore]``);
- :mod:`~mountopt.explorer.server`: the app served as a page by Voilà (``mountopt explore``).
"""

from __future__ import annotations

from typing import Any

from mountopt.explorer.state import Control, ExplorerState, Snapshot

__all__ = ["explore", "ExplorerState", "Snapshot", "Control"]


def explore(vehicle: Any = None, problem: Any = None, *,
            save_path: str = "explored_vehicle.toml", **kw: Any) -> Any:
    """The interactive explorer app of a design problem (a Jupyter widget).

    Parameters
    ----------
    vehicle : Vehicle, optional
        The start design (default the problem's vehicle, the paper preset).
    problem : DesignProblem, optional
        Default ``mountopt.problems.hf_force.make_problem(vehicle)``.
    save_path : str
        The file "save design" writes (editable in the app).
    **kw
        Passed to :class:`~mountopt.explorer.state.ExplorerState`.

    Returns
    -------
    ExplorerApp
        Displays itself in a notebook; ``.state`` is its
        :class:`~mountopt.explorer.state.ExplorerState`.
    """
    from mountopt.explorer.app import ExplorerApp
    return ExplorerApp(ExplorerState(vehicle, problem, **kw), save_path=save_path)
