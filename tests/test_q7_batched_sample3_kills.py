"""Q7(ii): ``run_many``'s refusal of a non-sequence and the progress bar it draws, by hand.

Written against a third random sample of mutants of ``bellman.experiments.cartpole_batched``
that the earlier Q7 tests let survive: the refusal of what is not a sequence of configs quoted
in full, and the bar of a one-process run (its label naming the setups, or counting them when
the names are long, its total, and that it is cleared when done, as every driver's bar is).
Training is replaced by a stand-in, so no environment is stepped and no process is started.
"""

from __future__ import annotations

import numpy as np
import pytest

import bellman.experiments.cartpole as cp
import bellman.experiments.cartpole_batched as cb
from bellman.validation import describe
from helpers import raises_exactly as _raises
from helpers import record_progress_bars


def _config(name: str, seeds: tuple[int, ...], n_episodes: int) -> cp.CartPoleConfig:
    return cp.CartPoleConfig(
        bins=(1, 1, 2, 2), n_episodes=n_episodes, seeds=seeds, eval_episodes=0, name=name
    )


@pytest.mark.parametrize(
    ("configs", "shown"),
    [("peer", "'peer' (str)"), (_config("a", (0,), 1), None), (7, "7 (int)")],
)
def test_run_many_refuses_what_is_not_a_sequence_of_configs_in_full(configs, shown):
    shown = describe(configs) if shown is None else shown
    _raises(f"configs must be a sequence of CartPoleConfig, got {shown}", cb.run_many, configs)


def _stand_ins(monkeypatch) -> list:
    """Stand-in progress bars and trainer; the list of the bars made."""
    bars = record_progress_bars(monkeypatch, cb)

    def fake_train_many(configs, progress=None, slots=None, tail=None):
        # Every agent "trains" one episode of 9 frames on a zero table.
        return [
            [cp.TrainResult(s, np.zeros((4, 2)), np.asarray([9], dtype=np.int64)) for s in c.seeds]
            for c in configs
        ]

    monkeypatch.setattr(cb, "train_many", fake_train_many)
    return bars


def test_run_many_s_bar_names_the_setups_counts_every_episode_and_is_cleared(monkeypatch):
    bars = _stand_ins(monkeypatch)
    configs = [_config("a", (0, 1), 3), _config("b", (5,), 4), _config("a", (2,), 2)]
    out = cb.run_many(configs, progress=False)
    (bar,) = bars
    # Names without repeats, in order: "a, b" (4 characters, under 40). Total: one step per
    # episode of every seed, 2 * 3 + 1 * 4 + 1 * 2 = 12. leave=False: the bar is cleared.
    assert bar.kwargs == {
        "total": 12,
        "desc": "CartPole a, b (batched)",
        "enabled": False,
        "leave": False,
    }
    assert [r.config for r in out] == configs
    assert [[s.frames.tolist() for s in r.seeds] for r in out] == [[[9], [9]], [[9]], [[9]]]


def test_run_many_s_bar_counts_the_setups_when_their_names_are_long(monkeypatch):
    bars = _stand_ins(monkeypatch)
    long_a, long_b = "a" * 20, "b" * 20  # "a...a, b...b": 42 characters, 40 or more
    cb.run_many([_config(long_a, (0,), 1), _config(long_b, (1,), 1)], progress=True)
    (bar,) = bars
    assert bar.kwargs["desc"] == "CartPole 2 setups (batched)"
    assert bar.kwargs["enabled"] is True and bar.kwargs["leave"] is False
    # Just under the limit: 19 + 2 + 18 = 39 characters, still named.
    bars.clear()
    cb.run_many([_config("a" * 19, (0,), 1), _config("b" * 18, (1,), 1)], progress=False)
    assert bars[0].kwargs["desc"] == f"CartPole {'a' * 19}, {'b' * 18} (batched)"
