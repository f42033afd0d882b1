"""Bad input to the extra credit's returns and TD learners (learning.returns, learning.td).

Each case must raise ValueError whose message names the parameter.
"""

from __future__ import annotations

import numpy as np
import pytest

from bellman.envs.random_walk import five_state_walk
from bellman.learning.returns import (
    lambda_return,
    lambda_weights,
    monte_carlo_return,
    n_step_return,
)
from bellman.learning.td import (
    monte_carlo_episode,
    n_step_td_batch,
    n_step_td_episode,
    offline_lambda_return_batch,
    offline_lambda_return_episode,
    pad_episodes,
    td_lambda_episode,
)
from validation_cases import case, check_refused

R1, V1 = [0.0, 1.0], [0.5, 0.5, 0.0]
V = np.zeros(6)
S = np.array([2, 3, 4, 5])
RW = np.array([0.0, 0.0, 1.0])
EPISODES = five_state_walk().episodes(np.random.default_rng(0), 3)
BATCH = pad_episodes(EPISODES)
VB = np.zeros((3, 2, 6))


class _Fake:
    def __init__(self, states, rewards):
        self.states, self.rewards = states, rewards


CASES = [
    case("nstep-rewards-str", lambda: n_step_return("01", V1, 1), "rewards"),
    case("nstep-values-bool", lambda: n_step_return(R1, [True, False, False], 1), "values"),
    case("nstep-shapes", lambda: n_step_return(R1, [0.0, 0.0], 1), "rewards|values"),
    case("nstep-rewards-nan", lambda: n_step_return([np.nan, 1.0], V1, 1), "rewards"),
    case("nstep-values-inf", lambda: n_step_return(R1, [np.inf, 0, 0], 1), "values"),
    case("nstep-n-zero", lambda: n_step_return(R1, V1, 0), "n"),
    case("nstep-n-float", lambda: n_step_return(R1, V1, 1.5), "n"),
    case("nstep-n-bool", lambda: n_step_return(R1, V1, True), "n"),
    case("nstep-n-str", lambda: n_step_return(R1, V1, "2"), "n"),
    case("nstep-gamma-large", lambda: n_step_return(R1, V1, 1, gamma=1.5), "gamma"),
    case("nstep-gamma-bool", lambda: n_step_return(R1, V1, 1, gamma=True), "gamma"),
    case("nstep-gamma-str", lambda: n_step_return(R1, V1, 1, gamma="0.9"), "gamma"),
    case("mc-rewards-str", lambda: monte_carlo_return("x"), "rewards"),
    case("mc-gamma-negative", lambda: monte_carlo_return(R1, gamma=-1.0), "gamma"),
    case("weights-lambda-large", lambda: lambda_weights(1.2, 5), "lambda"),
    case("weights-lambda-bool", lambda: lambda_weights(True, 5), "lambda"),
    case("weights-lambda-nan", lambda: lambda_weights(np.nan, 5), "lambda"),
    case("weights-horizon-zero", lambda: lambda_weights(0.5, 0), "horizon"),
    case("weights-horizon-float", lambda: lambda_weights(0.5, 2.5), "horizon"),
    case("lreturn-lambda-negative", lambda: lambda_return(R1, V1, -0.1), "lambda"),
    case("lreturn-lambda-str", lambda: lambda_return(R1, V1, "0.5"), "lambda"),
    case("lreturn-values-2d", lambda: lambda_return(R1, np.zeros((3, 1)), 0.5), "values"),
    # TD on one episode
    case("td-values-nan", lambda: n_step_td_episode(np.full(6, np.nan), S, RW, 1, 0.1), "values"),
    case("td-values-str", lambda: n_step_td_episode("V", S, RW, 1, 0.1), "values"),
    case("td-values-2d", lambda: n_step_td_episode(np.zeros((6, 1)), S, RW, 1, 0.1), "values"),
    case("td-states-float", lambda: n_step_td_episode(V, S.astype(float), RW, 1, 0.1), "states"),
    case(
        "td-states-bool",
        lambda: n_step_td_episode(V, np.array([True, False]), RW[:1], 1, 0.1),
        "states",
    ),
    case("td-states-range", lambda: n_step_td_episode(V, S + 1, RW, 1, 0.1), "states"),
    case("td-states-negative", lambda: n_step_td_episode(V, S - 3, RW, 1, 0.1), "states"),
    case("td-states-str", lambda: n_step_td_episode(V, "2345", RW, 1, 0.1), "states"),
    case("td-rewards-str", lambda: n_step_td_episode(V, S, ["0", "0", "1"], 1, 0.1), "rewards"),
    case("td-rewards-nan", lambda: n_step_td_episode(V, S, [0, np.nan, 1], 1, 0.1), "rewards"),
    case("td-lengths", lambda: n_step_td_episode(V, S, RW[:2], 1, 0.1), "states"),
    case("td-n-zero", lambda: n_step_td_episode(V, S, RW, 0, 0.1), "n"),
    case("td-alpha-negative", lambda: n_step_td_episode(V, S, RW, 1, -0.1), "alpha"),
    case("td-alpha-bool", lambda: n_step_td_episode(V, S, RW, 1, True), "alpha"),
    case("td-alpha-str", lambda: n_step_td_episode(V, S, RW, 1, "0.1"), "alpha"),
    case("td-alpha-nan", lambda: n_step_td_episode(V, S, RW, 1, np.nan), "alpha"),
    case("td-gamma-two", lambda: n_step_td_episode(V, S, RW, 1, 0.1, gamma=2.0), "gamma"),
    case("td-terminal-value", lambda: n_step_td_episode(np.ones(6), S, RW, 1, 0.1), "terminal"),
    case(
        "td-terminal-revisited",
        lambda: n_step_td_episode(V, [5, 4, 5], [0.0, 1.0], 1, 0.1),
        "terminal",
    ),
    case("tdl-online-str", lambda: td_lambda_episode(V, S, RW, 0.5, 0.1, online="yes"), "online"),
    case("tdl-online-int", lambda: td_lambda_episode(V, S, RW, 0.5, 0.1, online=1), "online"),
    case("tdl-lambda-two", lambda: td_lambda_episode(V, S, RW, 2.0, 0.1), "lambda"),
    case(
        "olr-sequential-str",
        lambda: offline_lambda_return_episode(V, S, RW, 0.5, 0.1, sequential="no"),
        "sequential",
    ),
    case(
        "olr-sequential-int",
        lambda: offline_lambda_return_episode(V, S, RW, 0.5, 0.1, sequential=0),
        "sequential",
    ),
    case("olr-lambda-str", lambda: offline_lambda_return_episode(V, S, RW, "0.5", 0.1), "lambda"),
    case("mc-episode-rewards-str", lambda: monte_carlo_episode(V, S, "001", 0.1), "rewards"),
    # batches
    case("pad-empty", lambda: pad_episodes([]), "episode"),
    case("pad-str", lambda: pad_episodes("ab"), "episodes"),
    case("pad-not-episodes", lambda: pad_episodes([1, 2]), "episodes"),
    case(
        "pad-float-states",
        lambda: pad_episodes([_Fake(np.array([0.0, 1.0]), np.array([1.0]))]),
        "episodes",
    ),
    case(
        "pad-nan-rewards",
        lambda: pad_episodes([_Fake(np.array([0, 1]), np.array([np.nan]))]),
        "episodes",
    ),
    case("batch-V-ndim", lambda: n_step_td_batch(np.zeros((3, 6)), BATCH, 1, [0.1, 0.2]), "V"),
    case(
        "batch-V-nan",
        lambda: n_step_td_batch(np.full((3, 2, 6), np.nan), BATCH, 1, [0.1, 0.2]),
        "V",
    ),
    case("batch-alphas-str", lambda: n_step_td_batch(VB, BATCH, 1, ["0.1", "0.2"]), "alphas"),
    case("batch-alphas-nan", lambda: n_step_td_batch(VB, BATCH, 1, [np.nan, 0.2]), "alphas"),
    case("batch-alphas-negative", lambda: n_step_td_batch(VB, BATCH, 1, [-0.1, 0.2]), "alphas"),
    case("batch-not-batch", lambda: n_step_td_batch(VB, EPISODES, 1, [0.1, 0.2]), "batch"),
    case(
        "batch-states-outside-V",
        lambda: n_step_td_batch(np.zeros((3, 2, 4)), BATCH, 1, [0.1, 0.2]),
        "states",
    ),
    case("batch-n-zero", lambda: n_step_td_batch(VB, BATCH, 0, [0.1, 0.2]), "n"),
    case("batch-gamma-str", lambda: n_step_td_batch(VB, BATCH, 1, [0.1, 0.2], gamma="1"), "gamma"),
    case(
        "lbatch-lambda-two",
        lambda: offline_lambda_return_batch(VB, BATCH, 2.0, [0.1, 0.2]),
        "lambda",
    ),
    case(
        "lbatch-terminal-value",
        lambda: offline_lambda_return_batch(np.ones((3, 2, 6)), BATCH, 0.5, [0.1, 0.2]),
        "terminal",
    ),
]


@pytest.mark.parametrize(("call", "param", "exc"), CASES)
def test_validation_ec_refuses(call, param, exc):
    check_refused(call, param, exc)
