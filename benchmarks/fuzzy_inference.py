"""Speed of the handcrafted controller: fuzzy_agent vs pyfuzzylite vs scikit-fuzzy.

All three evaluate the same handcrafted controller on the same random states,
in one run. pyfuzzylite loads our FLL export (exactly our semantics).
scikit-fuzzy has no singleton weighted average; the closest equivalent is
used: narrow triangles (half-width ``SKFUZZY_SPIKE``) at the singleton
positions, min implication, max aggregation and centroid, so its outputs
differ from ours (the maximum difference is printed). Its batch is too slow
for 100,000 states: it is timed on ``SKFUZZY_BATCH`` states and extrapolated.

Usage::

    python benchmarks/fuzzy_inference.py
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable

import numpy as np

from fuzzy_agent import handcrafted_actor, to_fll

BATCH = 100_000
SKFUZZY_BATCH = 2_000
SKFUZZY_SPIKE = 0.05
SEED = 0


def median_latency(function: Callable[[int], object], calls: int, repeats: int) -> float:
    """Median over ``repeats`` blocks of the time per call (s); ``function(i)`` is one call.

    ``i`` runs on across blocks, so each call sees a new state (up to 1000).
    """
    blocks = []
    for block in range(repeats):
        start = time.perf_counter()
        for index in range(block * calls, (block + 1) * calls):
            function(index)
        blocks.append((time.perf_counter() - start) / calls)
    return statistics.median(blocks)


def median_time(function: Callable[[], object], repeats: int) -> float:
    """Median wall time (s) of ``function()``."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    saved = np.geterr()
    import fuzzylite as fl
    import skfuzzy as fuzz
    from skfuzzy import control as ctrl

    np.seterr(**saved)

    actor = handcrafted_actor()
    theta_variable, size_variable = actor.inputs
    rng = np.random.default_rng(SEED)
    states = np.stack(
        [rng.uniform(-1.6, 1.6, BATCH), np.exp(rng.uniform(0.0, np.log(5280.0), BATCH)) - 1.0],
        axis=1,
    )
    state_list = [tuple(map(float, s)) for s in states[:1000]]

    # pyfuzzylite, from our FLL export
    engine = fl.FllImporter().from_string(to_fll(actor))
    theta_in, size_in = engine.input_variables
    command_out = engine.output_variables[0]

    def fuzzylite_one(index: int) -> float:
        theta_in.value, size_in.value = state_list[index % len(state_list)]
        engine.process()
        return float(np.asarray(command_out.value).ravel()[0])

    def fuzzylite_batch(batch: np.ndarray) -> np.ndarray:
        engine.input_values = batch
        engine.process()
        return np.asarray(engine.output_values[:, 0])

    # scikit-fuzzy, closest equivalent
    def universe(variable: object, points: int) -> np.ndarray:
        low, high = variable.minimum, variable.maximum  # type: ignore[attr-defined]
        grid = np.linspace(low, high, points)
        return np.unique(np.concatenate([grid, variable.quadruples.ravel()]))  # type: ignore[attr-defined]

    theta = ctrl.Antecedent(universe(theta_variable, 3201), "theta")
    size = ctrl.Antecedent(universe(size_variable, 5281), "d")
    for antecedent, variable in ((theta, theta_variable), (size, size_variable)):
        for name, quad in zip(variable.set_names, variable.quadruples, strict=True):
            antecedent[name] = fuzz.trapmf(antecedent.universe, quad.tolist())
    low, high = actor.output.span
    command = ctrl.Consequent(
        np.round(np.arange(low - 0.5, high + 0.5 + 1e-9, 0.01), 10), "command", "centroid"
    )
    for name, value in zip(actor.output.names, actor.output.values.tolist(), strict=True):
        command[name] = fuzz.trimf(
            command.universe, [value - SKFUZZY_SPIKE, value, value + SKFUZZY_SPIKE]
        )
    rules = [
        ctrl.Rule(
            theta[theta_variable.set_names[j]] & size[size_variable.set_names[k]],
            command[actor.output.names[m]],
        )
        for (j, k), m in np.ndenumerate(actor.rules.consequents)
    ]
    simulation = ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules), cache=False)
    # skfuzzy raises if no rule fires; with our partitions some rule always fires
    sk_states = states[:SKFUZZY_BATCH]

    def skfuzzy_one(index: int) -> float:
        s1, s2 = state_list[index % len(state_list)]
        simulation.input["theta"], simulation.input["d"] = s1, s2
        simulation.compute()
        return float(simulation.output["command"])

    def skfuzzy_batch(batch: np.ndarray) -> np.ndarray:
        simulation.input["theta"], simulation.input["d"] = batch[:, 0], batch[:, 1]
        simulation.compute()
        return np.asarray(simulation.output["command"])

    with np.errstate(divide="ignore", invalid="ignore"):
        ours_one = median_latency(lambda i: actor.crisp(state_list[i % 1000]), 2000, 15)
        fl_one = median_latency(fuzzylite_one, 50, 11)
        sk_one = median_latency(skfuzzy_one, 10, 7)
        ours_batch = median_time(lambda: actor.crisp_batch(states), 9)
        fl_batch = median_time(lambda: fuzzylite_batch(states), 5)
        sk_batch = median_time(lambda: skfuzzy_batch(sk_states), 2) * BATCH / SKFUZZY_BATCH
        fl_difference = float(np.max(np.abs(fuzzylite_batch(states) - actor.crisp_batch(states))))
        sk_difference = float(
            np.max(np.abs(skfuzzy_batch(sk_states) - actor.crisp_batch(sk_states)))
        )

    print(f"handcrafted controller, {BATCH:,} random states, {time.strftime('%Y-%m-%d')}")
    print(
        f"{'implementation':<34}{'one state (median)':>20}{'batch of 100,000':>20}{'states/s':>12}"
    )
    rows = [
        ("fuzzy_agent", ours_one, ours_batch),
        ("pyfuzzylite 8.0.6 (from our FLL)", fl_one, fl_batch),
        (f"scikit-fuzzy (batch from {SKFUZZY_BATCH:,})", sk_one, sk_batch),
    ]
    for name, one, batch in rows:
        print(f"{name:<34}{one * 1e6:>17.1f} us{batch * 1e3:>17.1f} ms{BATCH / batch:>12,.0f}")
    print(
        f"one state: {fl_one / ours_one:6.0f}x faster than pyfuzzylite (target >= 30x), "
        f"{sk_one / ours_one:.0f}x faster than scikit-fuzzy"
    )
    print(
        f"batch:     {fl_batch / ours_batch:6.1f}x faster than pyfuzzylite (target >= 3x), "
        f"{sk_batch / ours_batch:.0f}x faster than scikit-fuzzy"
    )
    print(
        f"max |ours - pyfuzzylite| = {fl_difference:.1e}; max |ours - scikit-fuzzy "
        f"equivalent| = {sk_difference:.2f} (not the same semantics)"
    )


if __name__ == "__main__":
    main()
