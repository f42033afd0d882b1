"""Extra credit: the random-walk studies' parameters, best step sizes and bias/variance tables.

Every sentence of ``report/sections/ec.tex`` about these numbers is decided here with
:class:`bellman.reporting.claims.Claims` (log in ``claims_ec.json``): the unconditional ones are
required, the data-dependent ones worded from the data.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from bellman.reporting.claims import Claims
from bellman.reporting.results import lookup
from bellman.reporting.tex import fmt, fmt_int, macro, tabular

#: Sampling noise allowed when a measured squared bias or variance is said to fall or rise
#: (or to be 0): the bias/variance study's estimates carry about this much Monte Carlo error.
NOISE_TOL = 2e-3
#: Standard errors allowed between the measured mean episode length and its closed form.
LENGTH_SE = 4

_ESTIMATES = {"zero": ("Zero", "$V = 0$"), "perturbed": ("Perturbed", r"$V = v_\pi + \epsilon$"),
              "true": ("True", r"$V = v_\pi$")}  # fmt: skip


def _key(x: float) -> str:
    return f"{float(x):g}"


def _num(x: float) -> str:
    """A parameter value as it is written in the text: ``0.975``, ``1``, ``512``."""
    return _key(x)


def _list(values: list[float]) -> str:
    return ", ".join(_num(v) for v in values)


def _best_table(rw: dict[str, Any]) -> str:
    cfg = rw["config"]
    rows = []
    ns, lams = cfg["ns"], cfg["lambdas"]
    for i in range(max(len(ns), len(lams))):
        row = []
        for params, best in (
            (ns, rw["n_step_best"]),
            (lams, rw["lambda_return_best"]),
        ):
            if i < len(params):
                b = best[_key(params[i])]
                alpha = lookup(b, "alpha", "number")
                row += [f"${_num(params[i])}$", f"${_num(alpha)}$", f"${fmt(b['rms'], 3)}$"]
            else:
                row += ["", "", ""]
        rows.append(row)
    header = ["$n$", r"best $\alpha$", "RMS", r"$\lambda$", r"best $\alpha$", "RMS"]
    return tabular(header, rows, align="rrr@{\\qquad}rrr")


def _bv_table(bv: dict[str, Any], kind: str, params: list[float], symbol: str) -> str:
    header = [symbol] + [f"${_num(p)}$" for p in params]
    rows = []
    for name, (_, label) in _ESTIMATES.items():
        if name not in bv["estimates"]:
            continue
        data = bv["estimates"][name][kind]
        rows.append([f"\\multicolumn{{{len(params) + 1}}}{{l}}{{{label}}}"])
        for field, title in (("squared_bias", r"\quad bias$^2$"), ("variance", r"\quad variance"),
                             ("mse", r"\quad MSE")):  # fmt: skip
            rows.append([title] + [f"${fmt(x, 3)}$" for x in data[field]])
    lines = [f"\\begin{{tabular}}{{l{'r' * len(params)}}}", "\\toprule",
             " & ".join(header) + r" \\", "\\midrule"]  # fmt: skip
    lines += [" & ".join(r) + r" \\" for r in rows]
    lines += ["\\bottomrule", "\\end{tabular}", ""]
    return "\n".join(lines)


def render(results: dict[str, Any]) -> dict[str, str]:
    """Render the extra credit's macros and tables from ``results['random_walk']``."""
    rw = results["random_walk"]
    cfg = rw["config"]
    bv = rw["bias_variance"]
    bcfg = bv["config"]
    alphas = cfg["alphas"]
    m = [
        macro("ECNumStates", fmt_int(cfg["n_states"])),
        macro("ECNumRuns", fmt_int(cfg["n_runs"])),
        macro("ECNumEpisodes", fmt_int(cfg["n_episodes"])),
        macro("ECSeed", str(int(cfg["seed"]))),
        macro("ECNList", _list(cfg["ns"])),
        macro("ECLambdaList", _list(cfg["lambdas"])),
        macro("ECNumAlphas", fmt_int(len(alphas))),
        macro("ECAlphaMin", _num(min(a for a in alphas if a > 0))),
        macro("ECAlphaMax", _num(max(alphas))),
        macro("ECMaxN", _num(max(cfg["ns"]))),
        macro("ECMeanEpisodeLength", fmt(rw["mean_episode_length"], 1)),
        macro("ECTrueLeft", fmt(rw["true_values"][0], 1)),
        macro("ECTrueRight", fmt(rw["true_values"][-1], 1)),
    ]
    for name, best, params in (("N", rw["n_step_best"], cfg["ns"]),
                               ("Lambda", rw["lambda_return_best"], cfg["lambdas"])):  # fmt: skip
        top = min(params, key=lambda p: lookup(best, (_key(p), "rms"), "number"))
        b = best[_key(top)]
        m += [
            macro(f"ECBest{name}", _num(top)),
            macro(f"ECBest{name}Alpha", _num(lookup(b, "alpha", "number"))),
            macro(f"ECBest{name}RMS", fmt(b["rms"], 3)),
        ]
    m += [
        macro("ECTDZeroRMS", fmt(rw["n_step_best"][_key(cfg["ns"][0])]["rms"], 3)),
        macro(
            "ECTDZeroAlpha",
            _num(lookup(rw, ("n_step_best", _key(cfg["ns"][0]), "alpha"), "number")),
        ),
        macro("ECMaxNRMS", fmt(rw["n_step_best"][_key(cfg["ns"][-1])]["rms"], 3)),
        macro("ECLambdaOneRMS", fmt(rw["lambda_return_best"][_key(cfg["lambdas"][-1])]["rms"], 3)),
        macro("ECBVSamples", fmt_int(bcfg["n_samples"])),
        macro("ECBVSeed", str(int(bcfg["seed"]))),
        macro("ECBVNoise", fmt(bcfg["noise_scale"], 1)),
    ]
    for name, (tag, _) in _ESTIMATES.items():
        if name not in bv["estimates"]:
            continue
        est = bv["estimates"][name]
        n_mse = np.asarray(est["n_step"]["mse"])
        l_mse = np.asarray(est["lambda_return"]["mse"])
        m += [
            macro(f"ECBV{tag}BestN", _num(bcfg["ns"][int(np.argmin(n_mse))])),
            macro(f"ECBV{tag}BestLambda", _num(bcfg["lambdas"][int(np.argmin(l_mse))])),
            macro(f"ECBV{tag}BiasOne", fmt(est["n_step"]["squared_bias"][0], 3)),
            macro(f"ECBV{tag}VarOne", fmt(est["n_step"]["variance"][0], 3)),
            macro(f"ECBV{tag}VarMC", fmt(est["lambda_return"]["variance"][-1], 3)),
        ]
    c = Claims("ec")
    m += _claims(rw, c)
    return {
        "claims_ec.json": c.record(),
        "ec_macros.tex": "".join(m),
        "ec_best_alpha_table.tex": _best_table(rw),
        "ec_bias_variance_n_table.tex": _bv_table(bv, "n_step", bcfg["ns"], "$n$"),
        "ec_bias_variance_lambda_table.tex": _bv_table(
            bv, "lambda_return", bcfg["lambdas"], r"$\lambda$"
        ),
    }


def _monotone(x: np.ndarray, rising: bool, tol: float = NOISE_TOL) -> bool:
    d = np.diff(x)
    return bool(np.all(d >= -tol) if rising else np.all(d <= tol))


def _claims(rw: dict[str, Any], c: Claims) -> list[str]:
    """Decide every sentence of ec.tex about the random-walk numbers; return their macros."""
    cfg = rw["config"]
    bv = rw["bias_variance"]
    bcfg = bv["config"]
    est = bv["estimates"]
    m: list[str] = []
    n = int(cfg["n_states"])
    m.append(macro("ECTrueStep", f"2/{n + 1}"))

    # gamma = 1 needs termination with probability one and a finite expected length.
    # Symmetric walk from state c, exits at 0 and n+1 (N = n+1): E[T] = c(N-c) and
    # Var[T] = c(N-c)((N-c)^2 + c^2 - 2)/3; the measured mean of the study's
    # n_runs * n_episodes independent episodes must lie within LENGTH_SE standard errors.
    centre = (n + 1) // 2
    big = n + 1
    expected = centre * (big - centre)
    var = expected * ((big - centre) ** 2 + centre**2 - 2) / 3
    count = int(cfg["n_runs"]) * int(cfg["n_episodes"])
    se = (var / count) ** 0.5
    measured = float(rw["mean_episode_length"])
    c.require(
        "mean_length_closed_form",
        "the measured mean episode length agrees with E[T] = c(n+1-c) from the centre state c "
        f"(within {LENGTH_SE} standard errors)",
        abs(measured - expected) <= LENGTH_SE * se,
        measured=measured,
        expected=expected,
        standard_error=se,
        episodes=count,
    )
    m += [macro("ECCentre", fmt_int(centre)), macro("ECExpectedLength", fmt_int(expected))]

    # (iii) and (vi): what the bias/variance tables show.
    for name in ("zero", "perturbed", "true"):
        e = est[name]
        for kind in ("n_step", "lambda_return"):
            c.require(
                f"{name}_{kind}_bias_falls",
                f"the measured squared bias of the {kind} target falls as n or lambda grows "
                f"(V = {name}, within sampling noise)",
                _monotone(lookup(e, f"{kind}.squared_bias", ndim=1), rising=False),
                squared_bias=e[kind]["squared_bias"],
                tol=NOISE_TOL,
            )
            c.require(
                f"{name}_{kind}_mc_unbiased",
                "the Monte Carlo end has no bias (within sampling noise)",
                abs(e[kind]["squared_bias"][-1]) <= NOISE_TOL,
                squared_bias=e[kind]["squared_bias"][-1],
            )
        c.require(
            f"{name}_n_step_variance_rises",
            f"the variance of G_(t:t+n) rises with n (V = {name})",
            _monotone(lookup(e, "n_step.variance", ndim=1), rising=True),
            variance=e["n_step"]["variance"],
        )
    true = est["true"]
    c.require(
        "true_no_bias",
        "with V = v_pi there is no bias at all (within sampling noise)",
        bool(
            np.all(np.abs(true["n_step"]["squared_bias"]) <= NOISE_TOL)
            and np.all(np.abs(true["lambda_return"]["squared_bias"]) <= NOISE_TOL)
        ),
        n_step=true["n_step"]["squared_bias"],
        lambda_return=true["lambda_return"]["squared_bias"],
    )
    c.require(
        "true_lambda_variance_rises",
        "with V = v_pi the variance of the lambda-return rises with lambda (as proved)",
        _monotone(lookup(true, "lambda_return.variance", ndim=1), rising=True),
        variance=true["lambda_return"]["variance"],
    )
    lams = [float(x) for x in bcfg["lambdas"]]
    ns = [int(x) for x in bcfg["ns"]]
    # The perturbed estimate: the variance of the lambda-return first falls, then rises.
    pv = lookup(est, "perturbed.lambda_return.variance", ndim=1)
    k = int(np.argmin(pv))
    falls_first = 0 < k < len(pv) - 1
    m.append(
        c.word(
            "ECBVPerturbedVarShape",
            falls_first,
            "falls before it rises",
            "rises from the start",
            variance=pv,
        )
    )
    m += [
        macro("ECBVPerturbedVarLambdaZero", fmt(pv[0], 3)),
        macro("ECBVPerturbedVarMinLambda", _num(lams[k])),
        macro("ECBVPerturbedVarMin", fmt(pv[k], 3)),
        macro("ECBVPerturbedVarLambdaOne", fmt(pv[-1], 3)),
    ]
    # V = 0: the squared bias of the lambda-return at lambda = 0.5 against lambda = 0.
    zb = lookup(est, "zero.lambda_return.squared_bias", ndim=1)
    half = lams.index(0.5) if 0.5 in lams else len(lams) // 2
    slow = bool(zb[half] > 0.5 * zb[0])
    m.append(
        c.word(
            "ECBVZeroBiasHalfWords",
            slow,
            "more than half of it is still there",
            "less than half of it is left",
            at_zero=zb[0],
            at_half=zb[half],
        )
    )
    m += [
        macro("ECBVZeroLambdaBiasZero", fmt(zb[0], 3)),
        macro("ECBVHalfLambda", _num(lams[half])),
        macro("ECBVZeroLambdaBiasHalf", fmt(zb[half], 3)),
    ]
    # V = v_pi: slow growth for moderate lambda, steep near 1.
    tv = lookup(true, "lambda_return.variance", ndim=1)
    mid = lams.index(0.8) if 0.8 in lams else len(lams) // 2
    c.require(
        "true_variance_slow_then_steep",
        "with V = v_pi the variance of the lambda-return grows slowly for moderate lambda "
        "(less than threefold up to lambda = 0.8) and steeply near 1 (more than tenfold after)",
        bool(tv[mid] < 3 * tv[0] and tv[-1] > 10 * tv[mid]),
        variance=tv,
    )
    m += [
        macro("ECBVTrueVarLambdaZero", fmt(tv[0], 3)),
        macro("ECBVMidLambda", _num(lams[mid])),
        macro("ECBVTrueVarLambdaMid", fmt(tv[mid], 3)),
        macro("ECBVTrueVarLambdaOne", fmt(tv[-1], 3)),
    ]
    # The best n or lambda moves toward one-step targets as the estimate improves.
    for kind, params in (("n_step", ns), ("lambda_return", lams)):
        best = [params[int(np.argmin(est[e][kind]["mse"]))] for e in ("zero", "perturbed", "true")]
        c.require(
            f"best_{kind}_moves_down",
            "the n or lambda that minimizes the MSE does not grow as the estimate improves "
            "(V = 0, perturbed, v_pi)",
            bool(best[0] >= best[1] >= best[2]),
            best=best,
        )
        if kind == "lambda_return":
            c.require(
                "best_lambda_perturbed_intermediate",
                "with the perturbed estimate too an intermediate lambda wins, neither end",
                best[1] not in (params[0], params[-1]),
                best=best[1],
            )
        c.require(
            f"best_{kind}_zero_intermediate",
            "with V = 0 the MSE is lowest at an intermediate n or lambda, neither end",
            best[0] not in (params[0], params[-1]),
            best=best[0],
        )
    # The learning study: intermediate n and lambda are best; best step size never grows.
    for kind, key, tag in (("n_step_best", "ns", "N"), ("lambda_return_best", "lambdas", "Lambda")):
        params = cfg[key]
        rms = [lookup(rw, (kind, _key(p), "rms"), "number") for p in params]
        alphas = [lookup(rw, (kind, _key(p), "alpha"), "number") for p in params]
        top = int(np.argmin(rms))
        c.require(
            f"learning_best_{tag.lower()}_intermediate",
            "in the learning study an intermediate n (lambda) is best, neither end",
            0 < top < len(params) - 1,
            rms=rms,
        )
        c.require(
            f"learning_{tag.lower()}_alpha_never_grows",
            "the best step size never grows with n (lambda)",
            _monotone(np.array(alphas), rising=False, tol=0.0),
            alphas=alphas,
        )
    return m
