"""Q7(ii): the scalar CartPole driver's bar and its refusal of a bad name, by their contracts.

Written against a fourth random sample of mutants of ``bellman.experiments.cartpole`` that the
earlier Q7 tests let survive: ``run`` opens one bar for all its seeds' episodes and must hand
that bar to ``train`` (which advances it by one per episode), and a non-string name is refused
with the package's message pattern, quoted in full.
"""

from __future__ import annotations

import numpy as np

import bellman.experiments.cartpole as cp
from helpers import raises_exactly as _raises


def test_run_hands_its_one_bar_to_every_training(monkeypatch):
    # run's bar counts len(seeds) * n_episodes, and train's docstring: "progress: optional
    # tqdm bar, advanced by one per episode" -- so the bar run opened is what train gets.
    opened = []
    real_bar = cp.progress_bar

    def recording_bar(*args, enabled, **kwargs):
        bar = real_bar(*args, enabled=False, **kwargs)
        opened.append((kwargs["total"], bar))
        return bar

    given = []

    def fake_train(cfg, seed, progress=None):
        given.append(progress)
        return cp.TrainResult(seed, np.zeros((4, 2)), np.asarray([7], dtype=np.int64))

    monkeypatch.setattr(cp, "progress_bar", recording_bar)
    monkeypatch.setattr(cp, "train", fake_train)
    config = cp.CartPoleConfig(bins=(1, 1, 2, 2), n_episodes=3, seeds=(0, 1), eval_episodes=0)
    cp.run(config, progress=False)
    assert len(opened) == 1 and opened[0][0] == 2 * 3
    assert len(given) == 2 and all(p is opened[0][1] for p in given)


def test_a_name_that_is_not_a_string_is_refused_in_the_package_words():
    # validation.fail: "name must be <expected>, got <repr> (<type>)".
    _raises("name must be a string, got 3 (int)", cp.CartPoleConfig, name=3)
