"""Q7 bad-input suite: bad arguments to the learning layer are refused, naming the parameter.

The learning layer (Q-learning core, schedules, CartPole discretizer, CartPole config, drivers
and batched trainer) refuses bad arguments with a ValueError naming the parameter, and accepts
the valid variants (numpy scalars and arrays, lists, tuples) with the same answer as the plain
Python form.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from numpy.testing import assert_array_equal

import bellman.experiments.cartpole as cp
import bellman.experiments.cartpole_batched as cb
from bellman.envs.cartpole import MAX_STATES, CartPoleDiscretizer
from bellman.learning.q_learning import epsilon_greedy, greedy_actions, q_learning_update
from bellman.learning.schedules import (
    Constant,
    ExponentialDecay,
    InverseTimeDecay,
    LinearDecay,
    LogarithmicDecay,
    from_dict,
)

NAN, INF = math.nan, math.inf
DISC = CartPoleDiscretizer(bins=(1, 3, 4, 4), low=(-2.4, -1, -0.2, -1), high=(2.4, 1, 0.2, 1))
SMALL = cp.ours_config(n_episodes=2, seeds=(0, 1), eval_episodes=0)


def _q() -> np.ndarray:
    return np.zeros((4, 2))


def _update(**kw):
    args = dict(
        q=_q(), state=0, action=1, reward=1.0, next_state=2, terminated=False, alpha=0.5, gamma=0.9
    )
    args.update(kw)
    q = args.pop("q")
    return q_learning_update(
        q, *(args.pop(k) for k in ("state", "action", "reward", "next_state", "terminated")), **args
    )


def _eg(q_values=(1.0, 2.0), epsilon=0.1, rng="default"):
    return epsilon_greedy(q_values, epsilon, np.random.default_rng(0) if rng == "default" else rng)


def _disc(**kw):
    args = dict(bins=(1, 3, 4, 4), low=(-2.4, -1, -0.2, -1), high=(2.4, 1, 0.2, 1))
    args.update(kw)
    return CartPoleDiscretizer(**args)


def _config(**kw):
    return cp.CartPoleConfig(**{"n_episodes": 2, "seeds": (0, 1), "eval_episodes": 0, **kw})


# Each case: (id, call, the parameter its message must name).
BAD = [
    # --- q_learning_update --------------------------------------------------------------------
    ("update q list", lambda: _update(q=[[0.0, 0.0]]), "q"),
    ("update q 1-d", lambda: _update(q=np.zeros(3)), "q"),
    ("update q int", lambda: _update(q=np.zeros((4, 2), dtype=int)), "q"),
    ("update q nan", lambda: _update(q=np.array([[NAN, 0.0]] * 4)), "q"),
    ("update q inf", lambda: _update(q=np.array([[INF, 0.0]] * 4)), "q"),
    ("update q no actions", lambda: _update(q=np.zeros((4, 0))), "q"),
    ("update state float", lambda: _update(state=1.0), "state"),
    ("update state bool", lambda: _update(state=True), "state"),
    ("update state str", lambda: _update(state="1"), "state"),
    ("update state out of range", lambda: _update(state=4), "state"),
    ("update state negative", lambda: _update(state=-1), "state"),
    ("update state batch shape", lambda: _update(state=[0, 1]), "state"),
    ("update action out of range", lambda: _update(action=2), "action"),
    ("update action float", lambda: _update(action=0.0), "action"),
    ("update next_state out of range", lambda: _update(next_state=9), "next_state"),
    ("update next_state none", lambda: _update(next_state=None), "next_state"),
    ("update reward nan", lambda: _update(reward=NAN), "reward"),
    ("update reward inf", lambda: _update(reward=-INF), "reward"),
    ("update reward str", lambda: _update(reward="1"), "reward"),
    ("update reward bool", lambda: _update(reward=True), "reward"),
    ("update reward shape", lambda: _update(reward=[1.0, 2.0]), "reward"),
    ("update terminated int", lambda: _update(terminated=0), "terminated"),
    ("update terminated str", lambda: _update(terminated="False"), "terminated"),
    ("update terminated float", lambda: _update(terminated=1.0), "terminated"),
    ("update alpha above 1", lambda: _update(alpha=1.5), "alpha"),
    ("update alpha negative", lambda: _update(alpha=-0.1), "alpha"),
    ("update alpha nan", lambda: _update(alpha=NAN), "alpha"),
    ("update alpha bool", lambda: _update(alpha=True), "alpha"),
    ("update alpha str", lambda: _update(alpha="0.5"), "alpha"),
    ("update gamma above 1", lambda: _update(gamma=1.01), "gamma"),
    ("update gamma str", lambda: _update(gamma="0.9"), "gamma"),
    ("update gamma bool", lambda: _update(gamma=False), "gamma"),
    ("update gamma nan", lambda: _update(gamma=NAN), "gamma"),
    ("update gamma array", lambda: _update(gamma=np.array([0.9])), "gamma"),
    ("update out shape", lambda: _update(out=np.zeros((3, 2))), "out"),
    ("update out list", lambda: _update(out=[[0.0] * 2] * 4), "out"),
    ("update out dtype", lambda: _update(out=np.zeros((4, 2), dtype=np.float32)), "out"),
    # --- epsilon_greedy / greedy_actions ------------------------------------------------------
    ("eg q nan", lambda: _eg(q_values=(NAN, 1.0)), "q_values"),
    ("eg q inf", lambda: _eg(q_values=(INF, 1.0)), "q_values"),
    ("eg q empty", lambda: _eg(q_values=()), "q_values"),
    ("eg q str", lambda: _eg(q_values="12"), "q_values"),
    ("eg q bools", lambda: _eg(q_values=(True, False)), "q_values"),
    ("eg q scalar", lambda: _eg(q_values=1.0), "q_values"),
    ("eg epsilon above 1", lambda: _eg(epsilon=1.2), "epsilon"),
    ("eg epsilon negative", lambda: _eg(epsilon=-0.5), "epsilon"),
    ("eg epsilon nan", lambda: _eg(epsilon=NAN), "epsilon"),
    ("eg epsilon str", lambda: _eg(epsilon="0.1"), "epsilon"),
    ("eg epsilon bool", lambda: _eg(epsilon=True), "epsilon"),
    (
        "eg epsilon wrong batch",
        lambda: _eg(q_values=np.zeros((3, 2)), epsilon=[0.1, 0.2]),
        "epsilon",
    ),
    ("eg rng RandomState", lambda: _eg(rng=np.random.RandomState(0)), "rng"),
    ("eg rng int", lambda: _eg(rng=0), "rng"),
    ("greedy nan", lambda: greedy_actions([NAN, 1.0]), "q_values"),
    ("greedy all nan", lambda: greedy_actions(np.full((3, 2), NAN)), "q_values"),
    ("greedy empty", lambda: greedy_actions(np.zeros((2, 0))), "q_values"),
    ("greedy str", lambda: greedy_actions("ab"), "q_values"),
    # --- schedules ----------------------------------------------------------------------------
    ("constant above 1", lambda: Constant(1.5), "value"),
    ("constant str", lambda: Constant("0.5"), "value"),
    ("constant bool", lambda: Constant(True), "value"),
    ("constant nan", lambda: Constant(NAN), "value"),
    ("linear end above start", lambda: LinearDecay(start=0.1, end=0.5, steps=10), "end"),
    ("linear steps float", lambda: LinearDecay(start=1.0, end=0.1, steps=10.0), "steps"),
    ("linear steps zero", lambda: LinearDecay(start=1.0, end=0.1, steps=0), "steps"),
    ("linear steps bool", lambda: LinearDecay(start=1.0, end=0.1, steps=True), "steps"),
    ("linear start above 1", lambda: LinearDecay(start=2.0, end=0.1, steps=5), "start"),
    (
        "exponential floor above start",
        lambda: ExponentialDecay(start=0.2, rate=0.9, minimum=0.5),
        "minimum",
    ),
    ("exponential rate zero", lambda: ExponentialDecay(start=1.0, rate=0.0), "rate"),
    ("exponential rate above 1", lambda: ExponentialDecay(start=1.0, rate=1.5), "rate"),
    ("exponential rate str", lambda: ExponentialDecay(start=1.0, rate="0.9"), "rate"),
    (
        "log floor above start",
        lambda: LogarithmicDecay(minimum=0.5, ratio=25, start=0.2),
        "minimum",
    ),
    ("log ratio zero", lambda: LogarithmicDecay(minimum=0.1, ratio=0), "ratio"),
    ("log ratio inf", lambda: LogarithmicDecay(minimum=0.1, ratio=INF), "ratio"),
    ("log ratio bool", lambda: LogarithmicDecay(minimum=0.1, ratio=True), "ratio"),
    (
        "inverse floor above start",
        lambda: InverseTimeDecay(start=0.3, scale=5, minimum=0.4),
        "minimum",
    ),
    ("inverse scale negative", lambda: InverseTimeDecay(start=1.0, scale=-5), "scale"),
    ("inverse power nan", lambda: InverseTimeDecay(start=1.0, scale=5, power=NAN), "power"),
    ("schedule t negative", lambda: Constant(0.5)(-1), "t"),
    ("schedule t float", lambda: Constant(0.5)(1.0), "t"),
    ("schedule t bool", lambda: Constant(0.5)(True), "t"),
    ("schedule t str", lambda: LinearDecay(start=1, end=0, steps=5)("3"), "t"),
    (
        "schedule t float array",
        lambda: LinearDecay(start=1, end=0, steps=5)(np.array([1.0, 2.0])),
        "t",
    ),
    ("schedule t negative array", lambda: LinearDecay(start=1, end=0, steps=5)([0, -2]), "t"),
    ("from_dict unknown kind", lambda: from_dict({"kind": "cosine"}), "kind"),
    ("from_dict not a dict", lambda: from_dict("constant"), "spec"),
    ("from_dict unknown key", lambda: from_dict({"kind": "constant", "value": 0.5, "x": 1}), "x"),
    ("from_dict missing key", lambda: from_dict({"kind": "linear", "start": 1.0}), "end"),
    # --- CartPoleDiscretizer ------------------------------------------------------------------
    ("disc bins length", lambda: _disc(bins=(1, 3, 4)), "bins"),
    ("disc bins zero", lambda: _disc(bins=(1, 3, 0, 4)), "bins[2]"),
    ("disc bins float", lambda: _disc(bins=(1, 3, 4.0, 4)), "bins[2]"),
    ("disc bins bool", lambda: _disc(bins=(1, True, 4, 4)), "bins[1]"),
    ("disc bins str", lambda: _disc(bins="1344"), "bins"),
    ("disc bins overflow", lambda: _disc(bins=(2**16,) * 4), "bins"),
    ("disc bins just above the cap", lambda: _disc(bins=(MAX_STATES + 1, 1, 1, 1)), "bins"),
    ("disc low length", lambda: _disc(low=(0, 0, 0)), "low"),
    ("disc low nan", lambda: _disc(low=(-2.4, NAN, -0.2, -1)), "low[1]"),
    ("disc low str", lambda: _disc(low=(-2.4, "-1", -0.2, -1)), "low[1]"),
    ("disc high inf", lambda: _disc(high=(2.4, 1, 0.2, INF)), "high[3]"),
    ("disc low not below high", lambda: _disc(low=(-2.4, -1, 0.2, -1)), "pole_angle"),
    ("disc obs nan", lambda: DISC([0.0, NAN, 0.0, 0.0]), "obs"),
    ("disc obs nan batch", lambda: DISC(np.array([[0.0] * 4, [0.0, 0.0, 0.0, NAN]])), "obs"),
    ("disc obs shape", lambda: DISC([0.0, 0.0, 0.0]), "obs"),
    ("disc obs str", lambda: DISC("0000"), "obs"),
    ("disc obs bool", lambda: DISC([True, False, True, False]), "obs"),
    ("disc bin_indices nan", lambda: DISC.bin_indices([NAN, 0, 0, 0]), "obs"),
    ("disc mirror out of range", lambda: DISC.mirror(48), "state"),
    ("disc mirror float", lambda: DISC.mirror(1.0), "state"),
    # --- CartPoleConfig -----------------------------------------------------------------------
    ("config seeds floats", lambda: _config(seeds=(1.0, 1.5)), "seeds[0]"),
    ("config seeds bool", lambda: _config(seeds=(True,)), "seeds[0]"),
    ("config seeds negative", lambda: _config(seeds=(0, -1)), "seeds[1]"),
    ("config seeds repeated", lambda: _config(seeds=(3, 3)), "seeds"),
    ("config seeds empty", lambda: _config(seeds=()), "seeds"),
    ("config seeds str", lambda: _config(seeds="01"), "seeds"),
    ("config seeds at eval base", lambda: _config(seeds=(0, 1_000_000)), "seeds"),
    ("config seeds 2-d array", lambda: _config(seeds=np.zeros((2, 2), dtype=int)), "seeds"),
    ("config mirror str", lambda: _config(mirror="False"), "mirror"),
    ("config mirror int", lambda: _config(mirror=1), "mirror"),
    ("config stop str", lambda: _config(stop_when_solved="yes"), "stop_when_solved"),
    ("config gamma str", lambda: _config(gamma="0.9"), "gamma"),
    ("config gamma bool", lambda: _config(gamma=True), "gamma"),
    ("config gamma above 1", lambda: _config(gamma=1.5), "gamma"),
    ("config gamma nan", lambda: _config(gamma=NAN), "gamma"),
    ("config alpha float", lambda: _config(alpha=0.5), "alpha"),
    ("config epsilon str", lambda: _config(epsilon="0.1"), "epsilon"),
    ("config q_init nan", lambda: _config(q_init=NAN), "q_init"),
    ("config q_init inf", lambda: _config(q_init=INF), "q_init"),
    ("config q_init str", lambda: _config(q_init="0"), "q_init"),
    ("config q_init bool", lambda: _config(q_init=False), "q_init"),
    ("config n_episodes zero", lambda: _config(n_episodes=0), "n_episodes"),
    ("config n_episodes float", lambda: _config(n_episodes=10.0), "n_episodes"),
    ("config n_episodes bool", lambda: _config(n_episodes=True), "n_episodes"),
    ("config eval_episodes negative", lambda: _config(eval_episodes=-1), "eval_episodes"),
    ("config eval_episodes float", lambda: _config(eval_episodes=2.5), "eval_episodes"),
    ("config eval_seed_base float", lambda: _config(eval_seed_base=1e6), "eval_seed_base"),
    ("config name int", lambda: _config(name=3), "name"),
    ("config bins overflow", lambda: _config(bins=(2**16,) * 4), "bins"),
    ("config bins float", lambda: _config(bins=(1, 1, 6.5, 12)), "bins[2]"),
    ("config low nan", lambda: _config(low=(NAN, -3, -0.4, -1)), "low[0]"),
    (
        "config mirror on asymmetric grid",
        lambda: _config(mirror=True, low=(-2.4, -3, -0.3, -0.87)),
        "mirror",
    ),
    # --- drivers ------------------------------------------------------------------------------
    ("train config", lambda: cp.train("ours", 0), "config"),
    ("train seed float", lambda: cp.train(SMALL, 1.0), "seed"),
    ("train seed bool", lambda: cp.train(SMALL, True), "seed"),
    ("train seed negative", lambda: cp.train(SMALL, -3), "seed"),
    ("train seed eval range", lambda: cp.train(SMALL, 1_000_000), "seed"),
    ("run config", lambda: cp.run({"bins": (1, 1, 6, 12)}), "config"),
    ("run progress str", lambda: cp.run(SMALL, progress="no"), "progress"),
    ("evaluate q nan", lambda: cp.evaluate(np.full((48, 2), NAN), DISC, [1]), "q"),
    ("evaluate q shape", lambda: cp.evaluate(np.zeros((5, 2)), DISC, [1]), "q"),
    ("evaluate q list", lambda: cp.evaluate([[0.0, 0.0]] * 48, DISC, [1]), "q"),
    ("evaluate disc", lambda: cp.evaluate(np.zeros((48, 2)), "disc", [1]), "discretizer"),
    ("evaluate seeds float", lambda: cp.evaluate(np.zeros((48, 2)), DISC, [1.5]), "seeds[0]"),
    ("evaluate seeds negative", lambda: cp.evaluate(np.zeros((48, 2)), DISC, [1, -2]), "seeds[1]"),
    ("episodes_to_solve nan", lambda: cp.episodes_to_solve([1.0, NAN]), "frames"),
    ("episodes_to_solve 2-d", lambda: cp.episodes_to_solve(np.zeros((2, 3))), "frames"),
    ("episodes_to_solve window", lambda: cp.episodes_to_solve([1, 2], window=0), "window"),
    (
        "episodes_to_solve threshold",
        lambda: cp.episodes_to_solve([1, 2], threshold="1"),
        "threshold",
    ),
    ("solve_quantile q", lambda: cp.solve_quantile([1, 2], 1.5), "q"),
    ("solve_quantile empty", lambda: cp.solve_quantile([], 0.5), "values"),
    ("solve_quantile float value", lambda: cp.solve_quantile([1.5, 2], 0.5), "values[0]"),
    ("solve_quantile bool value", lambda: cp.solve_quantile([True, 2], 0.5), "values[0]"),
    # --- batched ------------------------------------------------------------------------------
    ("batched config", lambda: cb.train_batched("ours"), "config"),
    ("batched slots zero", lambda: cb.train_batched(SMALL, slots=0), "slots"),
    ("batched slots float", lambda: cb.train_batched(SMALL, slots=2.0), "slots"),
    ("batched alphas count", lambda: cb.train_batched(SMALL, alphas=[Constant(0.5)]), "alphas"),
    ("batched alphas floats", lambda: cb.train_batched(SMALL, alphas=[0.5, 0.5]), "alphas"),
    ("batched alphas schedule", lambda: cb.train_batched(SMALL, alphas=Constant(0.5)), "alphas"),
    ("batched tail negative", lambda: cb.train_batched(SMALL, tail=-1), "tail"),
    ("batched tail float", lambda: cb.train_batched(SMALL, tail=1.5), "tail"),
    ("train_many one config", lambda: cb.train_many(SMALL), "configs"),
    ("train_many empty", lambda: cb.train_many([]), "configs"),
    ("train_many str", lambda: cb.train_many("ours"), "configs"),
    ("train_many entry", lambda: cb.train_many([SMALL, "ours"]), "configs[1]"),
    ("run_many workers zero", lambda: cb.run_many([SMALL], workers=0), "workers"),
    ("run_many workers float", lambda: cb.run_many([SMALL], workers=2.0), "workers"),
    ("run_many entry", lambda: cb.run_many([None]), "configs[0]"),
    ("run_many not a sequence", lambda: cb.run_many(SMALL), "configs"),
    ("run_batched config", lambda: cb.run_batched(None), "config"),
    ("run_batched progress", lambda: cb.run_batched(SMALL, progress=1), "progress"),
    ("eval_batched q shape", lambda: cb.evaluate_batched(np.zeros((2, 5, 2)), DISC, [1]), "q"),
    ("eval_batched q nan", lambda: cb.evaluate_batched(np.full((1, 48, 2), NAN), DISC, [1]), "q"),
    ("eval_batched q inf", lambda: cb.evaluate_batched(np.full((1, 48, 2), INF), DISC, [1]), "q"),
    (
        "eval_batched seeds",
        lambda: cb.evaluate_batched(np.zeros((1, 48, 2)), DISC, [1, -2]),
        "seeds[1]",
    ),
    (
        "eval_batched disc",
        lambda: cb.evaluate_batched(np.zeros((1, 48, 2)), "disc", [1]),
        "discretizer",
    ),
    ("initial_states seeds", lambda: cb.initial_states([0.5]), "seeds[0]"),
    ("sensitivity base", lambda: cb.sensitivity("ours", [(1, 3, 4, 4)], [Constant(0.5)]), "base"),
    ("sensitivity bins empty", lambda: cb.sensitivity(SMALL, [], [Constant(0.5)]), "bins_options"),
    (
        "sensitivity bins length",
        lambda: cb.sensitivity(SMALL, [(1, 3, 4)], [Constant(0.5)]),
        "bins_options[0]",
    ),
    (
        "sensitivity bins float",
        lambda: cb.sensitivity(SMALL, [(1, 3, 4, 4.5)], [Constant(0.5)]),
        "bins_options[0][3]",
    ),
    (
        "sensitivity alpha float",
        lambda: cb.sensitivity(SMALL, [(1, 3, 4, 4)], [0.5]),
        "alpha_options",
    ),
    ("sensitivity alpha empty", lambda: cb.sensitivity(SMALL, [(1, 3, 4, 4)], []), "alpha_options"),
    (
        "sensitivity seeds float",
        lambda: cb.sensitivity(SMALL, [(1, 3, 4, 4)], [Constant(0.5)], seeds=(0.5,)),
        "seeds[0]",
    ),
    (
        "sensitivity seeds repeated",
        lambda: cb.sensitivity(SMALL, [(1, 3, 4, 4)], [Constant(0.5)], seeds=(1, 1)),
        "seeds",
    ),
    (
        "sensitivity n_episodes",
        lambda: cb.sensitivity(SMALL, [(1, 3, 4, 4)], [Constant(0.5)], n_episodes=0),
        "n_episodes",
    ),
    (
        "sensitivity progress",
        lambda: cb.sensitivity(SMALL, [(1, 3, 4, 4)], [Constant(0.5)], progress="y"),
        "progress",
    ),
]


@pytest.mark.parametrize("call, name", [c[1:] for c in BAD], ids=[c[0] for c in BAD])
def test_bad_input_is_refused_naming_the_parameter(call, name):
    with pytest.raises(ValueError) as err:
        call()
    message = str(err.value)
    assert re.match(rf"^\W*{re.escape(name)}\b", message) or re.search(
        rf"(^|[\s(]){re.escape(name)}(\b|\W)", message
    ), message


# --- valid variants: numpy scalars and arrays, lists and tuples give the same answer -------------


def _same_array(a, b):
    assert_array_equal(np.asarray(a), np.asarray(b))


VALID = [
    (
        "update numpy ints and floats",
        lambda: _update(),
        lambda: _update(
            state=np.int64(0),
            action=np.int32(1),
            reward=np.float32(1.0),
            next_state=np.uint8(2),
            terminated=np.bool_(False),
            alpha=np.float64(0.5),
            gamma=np.float32(0.9),
        ),
    ),
    (
        "update 0-d arrays",
        lambda: _update(),
        lambda: _update(state=np.array(0), alpha=np.array(0.5)),
    ),
    ("update int reward", lambda: _update(reward=1.0), lambda: _update(reward=1)),
    (
        "update batch lists",
        lambda: q_learning_update(
            np.zeros((2, 3, 2)),
            np.array([0, 1]),
            np.array([1, 0]),
            np.array([1.0, 2.0]),
            np.array([2, 2]),
            np.array([False, True]),
            alpha=np.array([0.5, 0.25]),
            gamma=0.9,
        ),
        lambda: q_learning_update(
            np.zeros((2, 3, 2)),
            [0, 1],
            (1, 0),
            [1, 2],
            [2, 2],
            [False, True],
            alpha=[0.5, 0.25],
            gamma=0.9,
        ),
    ),
    (
        "eg list tuple array",
        lambda: _eg(q_values=[1.0, 2.0]),
        lambda: _eg(q_values=np.array([1, 2])),
    ),
    ("eg numpy epsilon", lambda: _eg(epsilon=0.5), lambda: _eg(epsilon=np.float32(0.5))),
    (
        "greedy list",
        lambda: greedy_actions([[0, 1], [3, 2]]),
        lambda: greedy_actions(np.array([[0.0, 1.0], [3.0, 2.0]])),
    ),
    ("constant numpy", lambda: Constant(0.5)(3), lambda: Constant(np.float32(0.5))(np.int64(3))),
    (
        "linear numpy steps",
        lambda: LinearDecay(start=1.0, end=0.1, steps=10)([0, 5, 20]),
        lambda: LinearDecay(start=np.float64(1), end=0.1, steps=np.int64(10))(np.array([0, 5, 20])),
    ),
    (
        "linear tuple t",
        lambda: LinearDecay(start=1.0, end=0.1, steps=10)((0, 5)),
        lambda: LinearDecay(start=1.0, end=0.1, steps=10)(np.array([0, 5], dtype=np.uint16)),
    ),
    (
        "log int params",
        lambda: LogarithmicDecay(minimum=0.1, ratio=25.0)(30),
        lambda: LogarithmicDecay(minimum=np.float32(0.1), ratio=np.int64(25))(30),
    ),
    (
        "inverse numpy",
        lambda: InverseTimeDecay(start=1.0, scale=5.0, power=0.8)(7),
        lambda: InverseTimeDecay(start=np.float64(1), scale=np.int32(5), power=np.float64(0.8))(
            np.int8(7)
        ),
    ),
    (
        "exponential numpy",
        lambda: ExponentialDecay(start=1.0, rate=0.9, minimum=0.1)(4),
        lambda: ExponentialDecay(start=1, rate=np.float64(0.9), minimum=np.float32(0.1))(4),
    ),
    (
        "from_dict numpy",
        lambda: from_dict({"kind": "constant", "value": 0.5})(0),
        lambda: from_dict({"kind": "constant", "value": np.float64(0.5)})(0),
    ),
    (
        "disc numpy bins",
        lambda: _disc().n_states,
        lambda: _disc(bins=np.array([1, 3, 4, 4])).n_states,
    ),
    (
        "disc list bounds",
        lambda: _disc()([0.1, 0.2, 0.05, -0.3]),
        lambda: _disc(low=[-2.4, -1, -0.2, -1], high=np.array([2.4, 1, 0.2, 1]))(
            np.array([0.1, 0.2, 0.05, -0.3])
        ),
    ),
    (
        "disc float32 obs",
        lambda: DISC([0.1, 0.2, 0.05, -0.3]),
        lambda: DISC(np.array([0.1, 0.2, 0.05, -0.3], dtype=np.float32).astype(float)),
    ),
    ("disc tuple obs", lambda: DISC([0.0, 0.5, 0.1, 0.3]), lambda: DISC((0, 0.5, 0.1, 0.3))),
    (
        "disc inf obs",
        lambda: DISC([0.0, INF, -INF, 0.0]),
        lambda: DISC(np.array([0.0, 1e300, -1e300, 0.0])),
    ),
    ("disc mirror numpy", lambda: DISC.mirror(5), lambda: DISC.mirror(np.int64(5))),
    (
        "config numpy seeds",
        lambda: _config(seeds=(0, 1)).seeds,
        lambda: _config(seeds=np.array([0, 1])).seeds,
    ),
    (
        "config list seeds",
        lambda: _config(seeds=(0, 1)).seeds,
        lambda: _config(seeds=[np.int32(0), 1]).seeds,
    ),
    (
        "config numpy fields",
        lambda: _config().to_dict(),
        lambda: _config(
            n_episodes=np.int64(2),
            gamma=np.float32(1.0),
            q_init=np.int64(0),
            eval_episodes=np.int8(0),
            mirror=np.bool_(False),
        ).to_dict(),
    ),
    (
        "config list bins",
        lambda: _config().to_dict(),
        lambda: _config(
            bins=[1, 1, 6, 12],
            low=np.array(cp.CartPoleConfig().low),
            high=list(cp.CartPoleConfig().high),
        ).to_dict(),
    ),
    ("train numpy seed", lambda: cp.train(SMALL, 1).q, lambda: cp.train(SMALL, np.int64(1)).q),
    (
        "evaluate numpy seeds",
        lambda: cp.evaluate(np.zeros((48, 2)), DISC, [1, 2]),
        lambda: cp.evaluate(np.zeros((48, 2)), DISC, np.array([1, 2])),
    ),
    (
        "eval_batched tuple seeds",
        lambda: cb.evaluate_batched(np.zeros((1, 48, 2)), DISC, [3]),
        lambda: cb.evaluate_batched(np.zeros((1, 48, 2)), DISC, (np.int64(3),)),
    ),
    (
        "solve_quantile numpy",
        lambda: cp.solve_quantile([100, 120, None], 0.5),
        lambda: cp.solve_quantile([np.int64(100), np.int32(120), None], np.float64(0.5)),
    ),
    (
        "episodes_to_solve numpy",
        lambda: cp.episodes_to_solve([500] * 100),
        lambda: cp.episodes_to_solve(
            np.full(100, 500, dtype=np.int64), window=np.int64(100), threshold=np.float32(475)
        ),
    ),
    (
        "batched numpy slots",
        lambda: cb.train_batched(SMALL, slots=2)[0].q,
        lambda: cb.train_batched(SMALL, slots=np.int64(1))[0].q,
    ),
]


def _canonical(x):
    if isinstance(x, dict):
        return {k: _canonical(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_canonical(v) for v in x]
    if isinstance(x, np.ndarray):
        return x.tolist()
    return x


@pytest.mark.parametrize("plain, variant", [c[1:] for c in VALID], ids=[c[0] for c in VALID])
def test_valid_variants_are_accepted_with_the_same_answer(plain, variant):
    a, b = plain(), variant()
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        _same_array(a, b)
    else:
        assert _canonical(a) == _canonical(b)


def test_config_stores_canonical_types():
    cfg = _config(
        seeds=np.array([3, 4]),
        gamma=np.float32(0.5),
        n_episodes=np.int64(3),
        mirror=np.bool_(False),
        bins=np.array([1, 1, 6, 12]),
    )
    assert cfg.seeds == (3, 4) and all(type(s) is int for s in cfg.seeds)
    assert type(cfg.gamma) is float and type(cfg.n_episodes) is int
    assert cfg.mirror is False and cfg.bins == (1, 1, 6, 12)


def test_suite_size():
    assert len(BAD) >= 100 and len(VALID) >= 25


def test_run_many_refuses_a_meanwhile_that_is_not_callable():
    with pytest.raises(ValueError, match="^meanwhile must be a callable or None"):
        cb.run_many([SMALL], progress=False, meanwhile=3)
