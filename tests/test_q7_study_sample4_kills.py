"""Q7(ii): the CartPole study passes its ``progress`` switch to the scalar cross-check too.

Written against a fourth random sample of mutants of ``bellman.experiments.cartpole_study``.
Training is replaced by the stand-ins of ``test_q7_study_sample_kills`` (hand-made results);
what is checked is the ``progress`` each driver is called with.
"""

from __future__ import annotations

import bellman.experiments.cartpole as cp
from bellman.experiments import cartpole_study as cs
from test_q7_study_sample_kills import SMALL, _result


def test_run_asks_every_driver_for_the_progress_it_was_given(monkeypatch):
    # run(progress=False) is how a headless build asks for no bars: neither the batched runs
    # nor the scalar cross-check may then draw one (and progress=True asks both for one).
    asked = []

    def fake_run_many(configs, progress=True, workers=1, meanwhile=None):
        asked.append(("many", progress))
        out = [_result(c, lambda s: [1], lambda s, c=c: [9] * c.eval_episodes) for c in configs]
        if meanwhile is not None:
            meanwhile()
        return out

    def fake_scalar_run(config, progress=True):
        asked.append(("scalar", progress))
        return _result(config, lambda s: [1], lambda s: [9] * config.eval_episodes)

    monkeypatch.setattr(cs, "run_many", fake_run_many)
    monkeypatch.setattr(cp, "run", fake_scalar_run)
    for flag in (False, True):
        asked.clear()
        cs.run(SMALL, progress=flag, workers=1)
        assert sorted(asked) == [("many", flag), ("scalar", flag)]
