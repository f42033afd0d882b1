"""The extra credit's "no bias at all with V = v_pi" claim: its message quotes both targets.

Uses the hand-made three-state fixture of ``test_ec_render.py``.
"""

from __future__ import annotations

import json

from bellman.reporting.claims import ClaimError
from bellman.reporting.sections import ec
from helpers import raises_exactly
from test_ec_render import results  # noqa: F401  (the fixture)


def test_true_no_bias_message_and_record_quote_both_targets(results):  # noqa: F811
    record = json.loads(ec.render(results)["claims_ec.json"])
    (claim,) = [d for d in record["claims"] if d["name"] == "true_no_bias"]
    # The fixture's V = v_pi squared biases: n in {1, 2, 4}, lambda in {0, 0.5, 0.8, 1}.
    assert claim["numbers"] == {"n_step": [0.0, 0.0, 0.0], "lambda_return": [0.0] * 4}
    # Falling and ending below NOISE_TOL = 2e-3 (so the per-target claims hold), but the
    # first value 0.004 exceeds it: "no bias at all" is false.
    results["random_walk"]["bias_variance"]["estimates"]["true"]["n_step"]["squared_bias"] = [
        0.004,
        0.003,
        0.001,
    ]
    raises_exactly(
        "claim ec:true_no_bias is contradicted by the data: the report says 'with V = v_pi "
        "there is no bias at all (within sampling noise)', but n_step = [0.004, 0.003, 0.001], "
        "lambda_return = [0.0, 0.0, 0.0, 0.0]",
        ec.render,
        results,
        exc=ClaimError,
    )
