"""Figure-6 style plots of a controller, saved to files (no pyplot, safe under Agg).

:func:`plot_controller` draws (a, b) the membership functions of both inputs,
(c) the output singletons on the command axis and (d) the control surface
``a(theta, d)`` with the command regions. :func:`plot_membership_comparison`
overlays two controllers' membership functions (e.g. before/after learning).
:func:`plot_run` draws a learner run's curves from its log rows. Files are written
atomically (:func:`aibo_common.files.save_figure_atomic`).
A very skewed input axis (breakpoints crowded near one end, like the ball
size) is drawn on a symmetric-log scale.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from aibo_common.files import save_figure_atomic
from fuzzy_agent.actor import FuzzyActor
from fuzzy_agent.outputs import SingletonOutput
from fuzzy_agent.terms import FloatArray
from fuzzy_agent.variables import InputVariable

SKEW_THRESHOLD = 0.1
"""An axis is skewed when its median breakpoint lies in the first 10 % of the range."""
GRID_POINTS = 400


def _linear_threshold(variable: InputVariable) -> float | None:
    """Symlog linear threshold for a skewed axis starting at 0, else ``None``."""
    span = variable.maximum - variable.minimum
    relative = (np.median(variable.breakpoints) - variable.minimum) / span
    if variable.minimum != 0.0 or relative >= SKEW_THRESHOLD:
        return None
    positive = variable.breakpoints[variable.breakpoints > 0]
    return float(positive.min()) if positive.size else span * 1e-3


def _grid(variable: InputVariable, points: int = GRID_POINTS) -> FloatArray:
    threshold = _linear_threshold(variable)
    if threshold is None:
        grid = np.linspace(variable.minimum, variable.maximum, points)
    else:
        linear = np.linspace(0.0, threshold, points // 4)
        grid = np.concatenate([linear, np.geomspace(threshold, variable.maximum, points)])
    return np.unique(np.concatenate([grid, variable.quadruples.ravel()]))


def _scale_axis(axis: Axes, variable: InputVariable, which: str = "x") -> None:
    threshold = _linear_threshold(variable)
    if threshold is not None:
        setter = axis.set_xscale if which == "x" else axis.set_yscale
        setter("symlog", linthresh=threshold)


def _draw_memberships(
    axis: Axes, variable: InputVariable, style: str = "-", label_suffix: str = ""
) -> None:
    grid = _grid(variable)
    memberships = variable.memberships(grid)
    for index, name in enumerate(variable.set_names):
        axis.plot(grid, memberships[:, index], style, color=f"C{index}", label=name + label_suffix)
    axis.set_xlabel(variable.name)
    axis.set_ylabel("membership")
    axis.set_ylim(-0.03, 1.08)


def _finish_membership_axis(axis: Axes, variable: InputVariable) -> None:
    _scale_axis(axis, variable)
    axis.set_xlim(variable.minimum, variable.maximum)


def _draw_output(axis: Axes, output: SingletonOutput) -> None:
    axis.stem(output.values, np.ones(output.n_singletons), basefmt=" ")
    for rank, (name, value) in enumerate(
        sorted(zip(output.names, output.values.tolist(), strict=True))
    ):
        lift = 6 + 12 * (rank % 2)  # alternate heights so neighbouring names do not overlap
        axis.annotate(name, (value, 1.0), textcoords="offset points", xytext=(0, lift), ha="center")
    low, high = output.span
    margin = 0.15 * (high - low or 1.0)
    axis.set_xlim(low - margin, high + margin)
    axis.set_ylim(0, 1.25)
    axis.set_xlabel(f"{output.name} axis (singletons)")
    axis.set_ylabel("membership")


def _draw_surface(figure: Figure, axis: Axes, actor: FuzzyActor) -> None:
    first, second = actor.inputs
    x, y = _grid(first), _grid(second)
    mesh_x, mesh_y = np.meshgrid(x, y)
    states = np.stack([mesh_x.ravel(), mesh_y.ravel()], axis=1)
    crisp = actor.crisp_batch(states).reshape(mesh_x.shape)
    low, high = actor.output.span
    image = axis.pcolormesh(
        mesh_x, mesh_y, crisp, shading="auto", cmap="coolwarm", vmin=low, vmax=high
    )
    commands = actor.output.nearest_batch(crisp)
    # command boundaries
    axis.contour(mesh_x, mesh_y, commands, levels=np.arange(actor.output.n_singletons) + 0.5,
                 colors="k", linewidths=0.6)  # fmt: skip
    figure.colorbar(image, ax=axis, label=f"crisp {actor.output.name} a")
    axis.set_xlabel(first.name)
    axis.set_ylabel(second.name)
    _scale_axis(axis, second, "y")
    axis.set_ylim(second.minimum, second.maximum)
    axis.set_title("control surface (lines: command boundaries)")


def _save(figure: Figure, path: str | os.PathLike[str], dpi: int = 120) -> Path:
    return save_figure_atomic(figure, path, dpi=dpi)


def plot_controller(
    actor: FuzzyActor, path: str | os.PathLike[str], *, title: str | None = None
) -> Path:
    """Save a figure-6 style overview of an actor.

    Args:
        actor: The controller.
        path: Image file (format from the suffix, e.g. ``.png``); parents created.
        title: Optional figure title.

    Returns:
        The path written.
    """
    figure = Figure(figsize=(11, 8), layout="constrained")
    axes = figure.subplots(2, 2)
    for axis, variable, tag in zip(axes[0], actor.inputs, "ab", strict=True):
        _draw_memberships(axis, variable)
        _finish_membership_axis(axis, variable)
        axis.legend(loc="center right")
        axis.set_title(f"({tag}) {variable.name} membership functions")
    _draw_output(axes[1, 0], actor.output)
    axes[1, 0].set_title("(c) output command singletons")
    _draw_surface(figure, axes[1, 1], actor)
    axes[1, 1].set_title("(d) " + axes[1, 1].get_title())
    if title:
        figure.suptitle(title)
    return _save(figure, path)


def plot_membership_comparison(
    before: FuzzyActor,
    after: FuzzyActor,
    path: str | os.PathLike[str],
    *,
    labels: Sequence[str] = ("before", "after"),
    title: str | None = None,
) -> Path:
    """Save the membership functions of two actors, dashed (before) vs solid (after).

    Args:
        before: Reference controller (e.g. the initial one).
        after: Compared controller (e.g. the learned one); same inputs' names and set counts.
        path: Image file; parents created.
        labels: Legend labels of the two controllers.
        title: Optional figure title.

    Returns:
        The path written.

    Raises:
        ValueError: If the two actors' inputs differ in name or set names.
    """
    for old, new in zip(before.inputs, after.inputs, strict=True):
        if (old.name, old.set_names) != (new.name, new.set_names):
            raise ValueError(
                f"cannot compare input {old.name!r} {old.set_names} "
                f"with {new.name!r} {new.set_names}"
            )
    figure = Figure(figsize=(11, 4), layout="constrained")
    axes = figure.subplots(1, 2)
    for axis, old, new in zip(axes, before.inputs, after.inputs, strict=True):
        _draw_memberships(axis, old, "--", f" ({labels[0]})")
        _draw_memberships(axis, new, "-", f" ({labels[1]})")
        _finish_membership_axis(axis, old)
        axis.legend(fontsize="small", ncols=2, loc="center right")
        axis.set_title(f"{old.name}: {labels[0]} (dashed) vs {labels[1]} (solid)")
    if title:
        figure.suptitle(title)
    return _save(figure, path)


def plot_run(
    rows: Sequence[Mapping[str, Any]], path: str | os.PathLike[str], *, title: str = ""
) -> Path:
    """Save learning curves (fitness, trial success rate, held-out success) against env steps.

    Args:
        rows: Log rows as in a learner run's ``log.csv`` (:data:`fuzzy_agent.learner.LOG_FIELDS`).
        path: Image file.
        title: Figure title.

    Returns:
        The path written.
    """
    steps = [r["env_steps"] for r in rows]
    figure = Figure(figsize=(10, 3.5), layout="constrained")
    axes = figure.subplots(1, 2)
    axes[0].plot(steps, [r["best_fitness"] for r in rows], label="generation best")
    axes[0].plot(steps, [r["mean_fitness"] for r in rows], label="generation mean")
    axes[0].plot(steps, [r["best_so_far_fitness"] for r in rows], "--", label="best so far")
    axes[0].set_xlabel("env steps")
    axes[0].set_ylabel("fitness")
    axes[0].legend(fontsize="small")
    axes[1].plot(steps, [r["success_rate"] for r in rows], label="training trials")
    evaluated = [
        (r["env_steps"], r["eval_success_rate"])
        for r in rows
        if r.get("eval_success_rate") is not None
    ]
    if evaluated:
        axes[1].plot(*zip(*evaluated, strict=True), "o-", label="best so far, held-out")
    axes[1].set_xlabel("env steps")
    axes[1].set_ylabel("success rate")
    axes[1].set_ylim(-0.02, 1.02)
    axes[1].legend(fontsize="small")
    if title:
        figure.suptitle(title)
    return _save(figure, path, dpi=110)
