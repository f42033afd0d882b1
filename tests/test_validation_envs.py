"""Bad input to the environments (Q3/Q6 gridworld, Q7 chain, EC random walks).

Each case must raise ValueError whose message names the parameter; float cells, bool
actions and string numbers are refused rather than truncated or coerced.
"""

from __future__ import annotations

import numpy as np
import pytest

from bellman.envs.chain import ChainEnv, chain_mdp, state_names
from bellman.envs.gridworld import Gridworld
from bellman.envs.random_walk import Episode, RandomWalk, five_state_walk
from validation_cases import case, check_refused

G = Gridworld()
RNG = np.random.default_rng(0)
WALK = five_state_walk()


def _env_step(action):
    env = ChainEnv()
    env.reset(seed=0)
    return env.step(action)


CASES = [
    # Gridworld config
    case("grid-size-one", lambda: Gridworld(size=1), "size"),
    case("grid-size-float", lambda: Gridworld(size=5.0), "size"),
    case("grid-size-bool", lambda: Gridworld(size=True), "size"),
    case("grid-size-str", lambda: Gridworld(size="5"), "size"),
    case("grid-size-np-float", lambda: Gridworld(size=np.float64(5)), "size"),
    case("grid-interp-upper", lambda: Gridworld(interpretation="IN"), "interpretation"),
    case("grid-interp-int", lambda: Gridworld(interpretation=1), "interpretation"),
    case("grid-interp-none", lambda: Gridworld(interpretation=None), "interpretation"),
    case("grid-a-float", lambda: Gridworld(a=(0.5, 1)), "a"),
    case("grid-a-outside", lambda: Gridworld(a=(5, 5)), "a"),
    case("grid-a-str", lambda: Gridworld(a="ab"), "a"),
    case("grid-a-three", lambda: Gridworld(a=(0, 1, 2)), "a"),
    case("grid-b-prime-bool", lambda: Gridworld(b_prime=(True, 3)), "b_prime"),
    case("grid-a-equals-b", lambda: Gridworld(b=(0, 1)), "A and B"),
    case("grid-reward-a-str", lambda: Gridworld(reward_a="10"), "reward_a"),
    case("grid-reward-b-bool", lambda: Gridworld(reward_b=True), "reward_b"),
    case("grid-off-board-nan", lambda: Gridworld(off_board=np.nan), "off_board"),
    # Gridworld.step / state / cell
    case("step-cell-floats", lambda: G.step((0.5, 1.7), "north"), "cell"),
    case("step-cell-whole-floats", lambda: G.step((0.0, 1.0), "north"), "cell"),
    case("step-cell-bool", lambda: G.step((True, 0), "north"), "cell"),
    case("step-cell-outside", lambda: G.step((0, 5), "north"), "cell"),
    case("step-cell-negative", lambda: G.step((-1, 0), "north"), "cell"),
    case("step-cell-str", lambda: G.step("00", "north"), "cell"),
    case("step-cell-none", lambda: G.step(None, "north"), "cell"),
    case("step-cell-one", lambda: G.step((0,), "north"), "cell"),
    case("step-cell-np-floats", lambda: G.step(np.array([0.0, 1.0]), "north"), "cell"),
    case("step-action-unknown", lambda: G.step((0, 0), "up"), "action"),
    case("step-action-bool", lambda: G.step((0, 0), True), "action"),
    case("step-action-four", lambda: G.step((0, 0), 4), "action"),
    case("step-action-negative", lambda: G.step((0, 0), -1), "action"),
    case("step-action-float", lambda: G.step((0, 0), 1.0), "action"),
    case("step-action-none", lambda: G.step((0, 0), None), "action"),
    case("state-floats", lambda: G.state((1.5, 2)), "cell"),
    case("cell-too-large", lambda: G.cell(25), "state"),
    case("cell-negative", lambda: G.cell(-1), "state"),
    case("cell-float", lambda: G.cell(1.0), "state"),
    case("cell-bool", lambda: G.cell(True), "state"),
    case("cell-str", lambda: G.cell("3"), "state"),
    case("to-mdp-gamma-str", lambda: G.to_mdp("0.9"), "gamma"),
    case("to-mdp-gamma-bool", lambda: G.to_mdp(True), "gamma"),
    case("to-mdp-gamma-large", lambda: G.to_mdp(1.5), "gamma"),
    case("to-mdp-sparse-str", lambda: G.to_mdp(0.9, sparse="yes"), "sparse"),
    case("to-mdp-sparse-int", lambda: G.to_mdp(0.9, sparse=1), "sparse"),
    case("grid-values-length", lambda: G.grid(np.zeros(24)), "values"),
    case("grid-values-str", lambda: G.grid("values"), "values"),
    # Chain
    case("chain-n-zero", lambda: ChainEnv(n_states=0), "n_states"),
    case("chain-n-float", lambda: ChainEnv(n_states=1.5), "n_states"),
    case("chain-n-bool", lambda: ChainEnv(n_states=True), "n_states"),
    case("chain-n-str", lambda: ChainEnv(n_states="5"), "n_states"),
    case("chain-n-too-many-names", lambda: ChainEnv(n_states=27), "n_states"),
    case("chain-left-str", lambda: ChainEnv(left_reward="1"), "left_reward"),
    case("chain-right-nan", lambda: ChainEnv(right_reward=np.nan), "right_reward"),
    case("chain-max-steps-zero", lambda: ChainEnv(max_steps=0), "max_steps"),
    case("chain-max-steps-float", lambda: ChainEnv(max_steps=2.5), "max_steps"),
    case("chain-max-steps-bool", lambda: ChainEnv(max_steps=True), "max_steps"),
    case("chain-step-bool", lambda: _env_step(True), "action"),
    case("chain-step-two", lambda: _env_step(2), "action"),
    case("chain-step-float", lambda: _env_step(0.5), "action"),
    case("chain-step-str", lambda: _env_step("left"), "action"),
    case("chain-mdp-gamma-str", lambda: chain_mdp(gamma="0.9"), "gamma"),
    case("chain-mdp-n-zero", lambda: chain_mdp(n_states=0), "n_states"),
    case("chain-state-names-zero", lambda: state_names(0), "n_states"),
    case("chain-state-names-bool", lambda: state_names(True), "n_states"),
    case("chain-mdp-reward-inf", lambda: chain_mdp(right_reward=np.inf), "right_reward"),
    # Random walk
    case("walk-n-even", lambda: RandomWalk(4), "n_states"),
    case("walk-n-zero", lambda: RandomWalk(0), "n_states"),
    case("walk-n-bool", lambda: RandomWalk(True), "n_states"),
    case("walk-n-float", lambda: RandomWalk(5.0), "n_states"),
    case("walk-n-str", lambda: RandomWalk("5"), "n_states"),
    case("walk-left-str", lambda: RandomWalk(5, left_reward="0"), "left_reward"),
    case("walk-right-nan", lambda: RandomWalk(5, right_reward=np.nan), "right_reward"),
    case("walk-rng-int", lambda: WALK.episode(0), "rng"),
    case("walk-start-outside", lambda: WALK.episode(RNG, start=5), "start"),
    case("walk-start-negative", lambda: WALK.episode(RNG, start=-1), "start"),
    case("walk-start-float", lambda: WALK.episode(RNG, start=1.5), "start"),
    case("walk-start-bool", lambda: WALK.episode(RNG, start=True), "start"),
    case("walk-count-negative", lambda: WALK.episodes(RNG, -1), "count"),
    case("walk-count-float", lambda: WALK.episodes(RNG, 1.5), "count"),
    case("walk-count-bool", lambda: WALK.episodes(RNG, True), "count"),
    case("episode-states-float", lambda: Episode(np.array([0.0, 1.0]), np.array([0.0])), "states"),
    case("episode-states-str", lambda: Episode("01", np.array([0.0])), "states"),
    case("episode-rewards-str", lambda: Episode(np.array([0, 1]), ["1"]), "rewards"),
    case("episode-lengths", lambda: Episode(np.array([0, 1]), np.array([0.0, 1.0])), "states"),
    case("episode-reward-nan", lambda: Episode(np.array([0, 1]), np.array([np.nan])), "rewards"),
    case("episode-states-negative", lambda: Episode(np.array([-1, 1]), np.array([0.0])), "states"),
]


@pytest.mark.parametrize(("call", "param", "exc"), CASES)
def test_validation_envs_refuses(call, param, exc):
    check_refused(call, param, exc)
