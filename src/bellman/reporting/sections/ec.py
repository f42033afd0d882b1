"""Extra credit: the random-walk studies' parameters, best step sizes and bias/variance tables."""

from __future__ import annotations

from typing import Any

import numpy as np

from bellman.reporting.tex import fmt, fmt_int, macro, tabular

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
                row += [f"${_num(params[i])}$", f"${_num(b['alpha'])}$", f"${fmt(b['rms'], 3)}$"]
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
        top = min(params, key=lambda p: best[_key(p)]["rms"])
        b = best[_key(top)]
        m += [
            macro(f"ECBest{name}", _num(top)),
            macro(f"ECBest{name}Alpha", _num(b["alpha"])),
            macro(f"ECBest{name}RMS", fmt(b["rms"], 3)),
        ]
    m += [
        macro("ECTDZeroRMS", fmt(rw["n_step_best"][_key(cfg["ns"][0])]["rms"], 3)),
        macro("ECTDZeroAlpha", _num(rw["n_step_best"][_key(cfg["ns"][0])]["alpha"])),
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
    return {
        "ec_macros.tex": "".join(m),
        "ec_best_alpha_table.tex": _best_table(rw),
        "ec_bias_variance_n_table.tex": _bv_table(bv, "n_step", bcfg["ns"], "$n$"),
        "ec_bias_variance_lambda_table.tex": _bv_table(
            bv, "lambda_return", bcfg["lambdas"], r"$\lambda$"
        ),
    }
