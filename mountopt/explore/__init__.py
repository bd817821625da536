"""The design explorer: sliders on a problem's design, live views, optimise from here.

- :mod:`~mountopt.explore.state`: the logic (controls -> vehicle -> numbers), no widgets;
- :mod:`~mountopt.explore.app`: the ipywidgets app on it (imported on call: ipywidgets
  is the optional extra ``mountopt[explore]``);
- :mod:`~mountopt.explore.server`: the app served as a page by Voilà (``mountopt explore``).
"""

from __future__ import annotations

from typing import Any

from mountopt.callable_package import make_callable
from mountopt.explore.state import Control, ExplorerState, Snapshot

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
        Passed to :class:`~mountopt.explore.state.ExplorerState`.

    Returns
    -------
    ExplorerApp
        Displays itself in a notebook; ``.state`` is its
        :class:`~mountopt.explore.state.ExplorerState`.
    """
    from mountopt.explore.app import ExplorerApp
    return ExplorerApp(ExplorerState(vehicle, problem, **kw), save_path=save_path)


make_callable(__name__, explore)
