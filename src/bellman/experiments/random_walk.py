"""The extra credit's studies on the 19-state random walk (Sutton & Barto 2018, Fig. 7.2, 12.3).

Two studies share one protocol (:class:`RandomWalkConfig`, :func:`run`): ``n_runs``
independent runs, each learning from ``V = 0`` over its first ``n_episodes`` episodes; after
every episode the RMS error over the states against the true values is taken, and the error
is averaged over the episodes and the runs, for every step size ``alpha`` and every ``n``
(online n-step TD) or ``lambda`` (the offline lambda-return algorithm).

Common random numbers: each run's episodes are generated once, from its own seeded generator,
and reused for every ``alpha``, every ``n`` and every ``lambda`` (the policy is fixed, so the
episodes do not depend on what is learned). The curves thus differ only by the algorithm.

The third study (:class:`BiasVarianceConfig`, :func:`run_bias_variance`) measures, for a
fixed value estimate, the bias and the variance of :math:`G^{(n)}_0` and
:math:`G^{\\lambda}_0` from every start state, the numbers behind parts (iii) and (vi).

Besides the measurements, each result's ``to_dict`` records what the report reads off them
(the best n and lambda, the step sizes they share, the closed forms the measurements are
held against), so that the report only formats and checks.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from bellman.envs.random_walk import RandomWalk
from bellman.learning.td import (
    EpisodeBatch,
    n_step_td_batch,
    offline_lambda_return_batch,
    pad_episodes,
)
from bellman.validation import (
    as_array,
    as_choice,
    as_float,
    as_float_sequence,
    as_int,
    as_int_sequence,
    fail,
)

#: The step sizes of both RMS studies: the textbook's grid 0, 0.1, ..., 1 refined, with
#: extra points below 0.1 where the best step size of large n and lambda lies.
DEFAULT_ALPHAS: tuple[float, ...] = (
    0.0, 0.005, 0.01, 0.02, 0.03, 0.04, 0.05, 0.075, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4,
    0.45, 0.5, 0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95, 1.0,
)  # fmt: skip


def key(x: float) -> str:
    """The JSON key of a parameter value: ``f"{x:g}"`` (``0.975 -> "0.975"``, ``1.0 -> "1"``)."""
    return f"{as_float(x, 'x'):g}"


def _store(obj: Any, **checked: Any) -> None:
    """Store checked values (canonical types) on a frozen dataclass."""
    for name, value in checked.items():
        object.__setattr__(obj, name, value)


def _odd_states(n: Any) -> int:
    n = as_int(n, "n_states", minimum=1)
    if n % 2 == 0:
        raise fail("n_states", "a positive odd integer", n)
    return n


def _keyed_floats(values: Any, name: str) -> tuple[float, ...]:
    """Numbers in ``[0, 1]``, distinct, and distinct as JSON keys (``f"{x:g}"``) too."""
    out = as_float_sequence(values, name, low=0.0, high=1.0, unique=True)
    keys = [key(x) for x in out]
    if len(set(keys)) != len(keys):
        dup = next(k for k in keys if keys.count(k) > 1)
        raise ValueError(
            f"{name} must differ in their first 6 significant digits (their JSON keys), "
            f"got two values written {dup!r}"
        )
    return out


@dataclass(frozen=True)
class RandomWalkConfig:
    """Configuration of the two RMS-error studies (Figures 7.2 and 12.3 of the textbook)."""

    n_states: int = 19
    """Number of non-terminal states of the walk (exits -1 on the left, +1 on the right)."""
    n_runs: int = 100
    """Independent runs, each with its own episodes, averaged over."""
    n_episodes: int = 10
    """Episodes per run; the error is averaged over the values after each of them."""
    seed: int = 20200424
    """Root seed; run ``i`` draws its episodes from ``SeedSequence(seed).spawn(n_runs)[i]``."""
    ns: tuple[int, ...] = (1, 2, 4, 8, 16, 32, 64, 128, 256, 512)
    """The n of the n-step TD study (Figure 7.2)."""
    lambdas: tuple[float, ...] = (0.0, 0.4, 0.8, 0.9, 0.95, 0.975, 0.99, 1.0)
    """The lambda of the offline lambda-return study (Figure 12.3)."""
    alphas: tuple[float, ...] = DEFAULT_ALPHAS
    """Step sizes in ``[0, 1]``, the same for every n and lambda."""

    def __post_init__(self) -> None:
        _store(
            self,
            n_states=_odd_states(self.n_states),
            n_runs=as_int(self.n_runs, "n_runs", minimum=1),
            n_episodes=as_int(self.n_episodes, "n_episodes", minimum=1),
            seed=as_int(self.seed, "seed", minimum=0),
            ns=as_int_sequence(self.ns, "ns", minimum=1, unique=True),
            lambdas=_keyed_floats(self.lambdas, "lambdas"),
            alphas=_keyed_floats(self.alphas, "alphas"),
        )

    def walk(self) -> RandomWalk:
        """The walk studied: ``n_states`` states, rewards -1 (left exit) and +1 (right exit)."""
        return RandomWalk(self.n_states, left_reward=-1.0, right_reward=1.0)


@dataclass(frozen=True)
class RandomWalkResult:
    """RMS errors of the two studies, ``[parameter, alpha]``, averaged over runs and episodes."""

    config: RandomWalkConfig
    true_values: np.ndarray
    n_step_rms: np.ndarray
    """``(len(ns), len(alphas))``."""
    lambda_return_rms: np.ndarray
    """``(len(lambdas), len(alphas))``."""
    mean_episode_length: float

    def to_dict(self) -> dict[str, Any]:
        """The fragment's ``random_walk`` entries (string keys: ``str(n)``, ``f"{x:g}"``).

        Beside the curves and each curve's best step size: ``best_n`` and ``best_lambda`` (the
        parameters whose best RMS is least, exact ties all listed, with that step size and
        RMS), ``shared_best_alpha`` (runs of neighbouring n, or lambda, whose best step sizes
        are equal), ``max_n_monte_carlo_gap`` (the largest gap, over the step sizes, between the
        curve of the largest n and that of lambda = 1, ``None`` without lambda = 1),
        ``smallest_positive_alpha``, ``true_values_gap`` (the largest gap between the true
        values and ``2i/(n+1) - 1``) and ``episode_length`` (:func:`episode_length_check`).
        """
        cfg = self.config

        def table(params: tuple, rms: np.ndarray) -> dict[str, dict[str, float]]:
            return {
                key(p): {key(a): float(v) for a, v in zip(cfg.alphas, row, strict=True)}
                for p, row in zip(params, rms, strict=True)
            }

        def best(params: tuple, rms: np.ndarray) -> dict[str, dict[str, float]]:
            i = np.argmin(rms, axis=1)
            return {
                key(p): {"alpha": float(cfg.alphas[j]), "rms": float(rms[k, j])}
                for k, (p, j) in enumerate(zip(params, i, strict=True))
            }

        def overall(params: tuple, rms: np.ndarray, name: str) -> dict[str, Any]:
            least = rms.min(axis=1)
            top = minimizers(params, least)
            row = params.index(top[0])
            return {name: top, "alpha": best(params, rms)[key(top[0])]["alpha"],
                    "rms": float(least[row])}  # fmt: skip

        n = cfg.n_states
        closed = 2.0 * np.arange(1, n + 1) / (n + 1) - 1.0
        alphas_n = [float(cfg.alphas[j]) for j in np.argmin(self.n_step_rms, axis=1)]
        alphas_l = [float(cfg.alphas[j]) for j in np.argmin(self.lambda_return_rms, axis=1)]
        gap = None
        if 1.0 in cfg.lambdas:
            mc = self.lambda_return_rms[cfg.lambdas.index(1.0)]
            gap = float(np.max(np.abs(self.n_step_rms[int(np.argmax(cfg.ns))] - mc)))
        return {
            "config": asdict(cfg),
            "true_values": self.true_values,
            "mean_episode_length": self.mean_episode_length,
            "n_step_rms": table(cfg.ns, self.n_step_rms),
            "lambda_return_rms": table(cfg.lambdas, self.lambda_return_rms),
            "n_step_best": best(cfg.ns, self.n_step_rms),
            "lambda_return_best": best(cfg.lambdas, self.lambda_return_rms),
            "best_n": overall(cfg.ns, self.n_step_rms, "n"),
            "best_lambda": overall(cfg.lambdas, self.lambda_return_rms, "lambda"),
            "shared_best_alpha": {
                "n_step": shared_runs(list(cfg.ns), alphas_n),
                "lambda_return": shared_runs(list(cfg.lambdas), alphas_l),
            },
            "max_n_monte_carlo_gap": gap,
            "smallest_positive_alpha": min((a for a in cfg.alphas if a > 0), default=None),
            "true_values_gap": float(np.max(np.abs(self.true_values - closed))),
            "episode_length": episode_length_check(cfg, self.mean_episode_length),
        }


def minimizers(params: Any, values: Any) -> list:
    """Every parameter at which ``values`` takes its least value (exact ties all listed)."""
    values = as_array(values, "values", ndim=1)
    if len(params) != values.size or not values.size:
        raise ValueError(
            f"params and values must have one entry each, the same number, got {len(params)} "
            f"params and {values.size} values"
        )
    least = values.min()
    return [p for p, v in zip(params, values, strict=True) if v == least]


def shared_runs(params: Any, values: Any) -> list[list]:
    """Runs of two or more neighbouring parameters whose values are equal.

    ``shared_runs([1, 2, 4, 8], [0.5, 0.2, 0.2, 0.2]) == [[2, 4, 8]]``.
    """
    if len(params) != len(values):
        raise ValueError(
            f"params and values must have the same length, got {len(params)} and {len(values)}"
        )
    runs: list[list] = []
    for i in range(1, len(params)):
        if values[i] == values[i - 1]:
            if runs and runs[-1][-1] == params[i - 1]:
                runs[-1].append(params[i])
            else:
                runs.append([params[i - 1], params[i]])
    return runs


def episode_length_moments(n_states: int, start: int) -> tuple[float, float]:
    r"""Mean and variance of the length of a symmetric walk from ``start`` (0-based).

    With :math:`N = n + 1` and :math:`i` = ``start + 1`` the position counted from the left
    exit (exits at 0 and :math:`N`), the gambler's-ruin formulas

    .. math:: \mathbb E_i[T] = i(N - i), \qquad
              \operatorname{Var}_i[T] = i(N - i)\bigl((N - i)^2 + i^2 - 2\bigr)/3 .
    """
    n = _odd_states(n_states)
    start = as_int(start, "start", minimum=0, maximum=n - 1)
    i, big = start + 1, n + 1
    mean = i * (big - i)
    return float(mean), mean * ((big - i) ** 2 + i**2 - 2) / 3


def episode_length_check(config: RandomWalkConfig, measured: float) -> dict[str, float]:
    r"""The measured mean episode length against its closed form, in standard errors.

    The study's ``n_runs * n_episodes`` episodes are independent and all start in the walk's
    middle state; their mean has standard error :math:`\sqrt{\operatorname{Var}[T]/m}`.
    """
    _check_config(config, RandomWalkConfig)
    measured = as_float(measured, "measured")
    walk = config.walk()
    mean, var = episode_length_moments(config.n_states, walk.start)
    count = config.n_runs * config.n_episodes
    se = float(np.sqrt(var / count))
    return {
        "start_position": walk.start + 1,
        "expected": mean,
        "variance": var,
        "n_episodes": count,
        "standard_error": se,
        # se = 0 only on a one-state walk, whose every episode is one step long.
        "z": abs(measured - mean) / se if se > 0 else 0.0,
    }


def episode_batches(config: RandomWalkConfig) -> list[EpisodeBatch]:
    """The studies' episodes: batch ``e`` holds episode ``e`` of every run (seeded per run)."""
    _check_config(config, RandomWalkConfig)
    walk = config.walk()
    seeds = np.random.SeedSequence(config.seed).spawn(config.n_runs)
    per_run = [walk.episodes(np.random.default_rng(s), config.n_episodes) for s in seeds]
    return [pad_episodes([run[e] for run in per_run]) for e in range(config.n_episodes)]


def rms_totals(
    config: RandomWalkConfig, batches: list[EpisodeBatch], learner: Any, params: tuple
) -> np.ndarray:
    """Each run's RMS error summed over the episodes, ``[parameter, run, alpha]``.

    Every run starts from ``V = 0`` and learns with ``learner(V, batch, param, alphas)``; after
    each episode the RMS error over the states is taken and added up. :func:`rms_study` averages
    these sums over the episodes and runs; the grader keeps the runs apart to judge the spread.
    """
    _check_config(config, RandomWalkConfig)
    if isinstance(batches, str) or not isinstance(batches, list | tuple) or not batches:
        raise fail("batches", "a non-empty list of EpisodeBatch", batches)
    if not callable(learner):
        raise fail("learner", "a callable learner(V, batch, param, alphas)", learner)
    walk = config.walk()
    truth = walk.true_values()
    alphas = np.asarray(config.alphas, dtype=float)
    out = np.empty((len(params), config.n_runs, alphas.size))
    for k, p in enumerate(params):
        V = np.zeros((config.n_runs, alphas.size, walk.n_states + 1))
        total = np.zeros((config.n_runs, alphas.size))
        for batch in batches:
            V = learner(V, batch, p, alphas)
            total += np.sqrt(np.mean((V[:, :, : walk.n_states] - truth) ** 2, axis=-1))
        out[k] = total
    return out


def rms_study(
    config: RandomWalkConfig, batches: list[EpisodeBatch], learner: Any, params: tuple
) -> np.ndarray:
    """Average RMS error ``[parameter, alpha]`` of ``learner(V, batch, param, alphas)``.

    :func:`rms_totals` averaged over the runs and divided by the number of episodes.
    """
    totals = rms_totals(config, batches, learner, params)
    out = np.empty((totals.shape[0], totals.shape[2]))
    for k, total in enumerate(totals):
        out[k] = total.mean(axis=0) / len(batches)
    return out


def run(config: RandomWalkConfig = RandomWalkConfig()) -> RandomWalkResult:
    """Run the n-step TD study and the offline lambda-return study on the same episodes."""
    _check_config(config, RandomWalkConfig)
    batches = episode_batches(config)
    lengths = np.concatenate([b.lengths for b in batches])
    return RandomWalkResult(
        config=config,
        true_values=config.walk().true_values(),
        n_step_rms=rms_study(config, batches, n_step_td_batch, config.ns),
        lambda_return_rms=rms_study(config, batches, offline_lambda_return_batch, config.lambdas),
        mean_episode_length=float(lengths.mean()),
    )


# --------------------------------------------------------------------------------------------
# Bias and variance of G^(n) and G^lambda for a fixed value estimate
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class BiasVarianceConfig:
    """Configuration of the bias/variance measurement behind parts (iii) and (vi)."""

    n_states: int = 19
    """The walk (as in :class:`RandomWalkConfig`)."""
    n_samples: int = 2000
    """Episodes sampled from each start state."""
    seed: int = 4771
    """Root seed: one child per start state, one more for the perturbed estimate."""
    ns: tuple[int, ...] = (1, 2, 4, 8, 16, 32, 64, 128, 256, 512)
    """The n of the n-step returns measured."""
    lambdas: tuple[float, ...] = (
        0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.975, 0.99, 1.0,
    )  # fmt: skip
    """The lambda of the lambda-returns measured."""
    noise_scale: float = 0.5
    """Standard deviation of the fixed Gaussian error added to v_pi in the "perturbed" estimate."""
    estimates: tuple[str, ...] = field(default=("zero", "perturbed", "true"))
    """Fixed estimates V: "zero" (V = 0, where learning starts), "perturbed" (v_pi plus a fixed
    seeded error), "true" (V = v_pi exactly: every return is unbiased)."""

    def __post_init__(self) -> None:
        est = self.estimates
        if isinstance(est, str) or not isinstance(est, tuple | list) or not est:
            raise fail("estimates", "a non-empty tuple of 'zero', 'perturbed', 'true'", est)
        est = tuple(
            as_choice(e, f"estimates[{i}]", ("zero", "perturbed", "true"))
            for i, e in enumerate(est)
        )
        if len(set(est)) != len(est):
            raise ValueError(f"estimates must not repeat a value, got {est!r}")
        _store(
            self,
            n_states=_odd_states(self.n_states),
            # The variances are sample variances (ddof = 1): two samples at least.
            n_samples=as_int(self.n_samples, "n_samples", minimum=2),
            seed=as_int(self.seed, "seed", minimum=0),
            ns=as_int_sequence(self.ns, "ns", minimum=1, unique=True),
            lambdas=_keyed_floats(self.lambdas, "lambdas"),
            noise_scale=as_float(self.noise_scale, "noise_scale", low=0.0),
            estimates=est,
        )


@dataclass(frozen=True)
class BiasVarianceResult:
    """Per estimate, per parameter and per start state: the mean error and the variance."""

    config: BiasVarianceConfig
    true_values: np.ndarray
    estimates: dict[str, np.ndarray]
    """The fixed value estimates, ``(n_states,)`` each."""
    n_step_bias: dict[str, np.ndarray]
    """``E[G^(n)_0 | S_0 = s] - v_pi(s)`` estimated, ``(len(ns), n_states)`` per estimate."""
    n_step_variance: dict[str, np.ndarray]
    """``Var[G^(n)_0 | S_0 = s]`` (sample variance), ``(len(ns), n_states)``."""
    lambda_bias: dict[str, np.ndarray]
    lambda_variance: dict[str, np.ndarray]

    def summary(self, bias: np.ndarray, variance: np.ndarray) -> dict[str, np.ndarray]:
        """State-averaged squared bias, variance and their sum, one entry per parameter.

        The squared bias is estimated without bias: ``(mean - v)^2 - variance / n_samples``,
        so that an unbiased return shows about 0 instead of the sampling noise.
        """
        sq = np.mean(bias**2 - variance / self.config.n_samples, axis=1)
        var = np.mean(variance, axis=1)
        return {"squared_bias": sq, "variance": var, "mse": sq + var}

    def to_dict(self) -> dict[str, Any]:
        """The fragment's ``random_walk.bias_variance`` entry.

        Per estimate and target, beside the tables: ``least_mse_at`` and
        ``least_variance_at``, the parameters where the state-averaged MSE and variance are
        least (exact ties all listed); and ``monte_carlo_variance``, the closed form
        :math:`\\overline{1 - v_\\pi(s)^2}` of the full return's variance averaged over the
        start states (a return is -1 or +1, so its variance is :math:`1 - v_\\pi(s)^2`).
        """
        cfg = self.config
        out: dict[str, Any] = {
            "config": asdict(cfg),
            "true_values": self.true_values,
            "monte_carlo_variance": float(np.mean(1.0 - self.true_values**2)),
            "estimates": {},
        }
        for name in cfg.estimates:
            entry: dict[str, Any] = {"values": self.estimates[name]}
            for kind, params, bias, variance in (
                ("n_step", cfg.ns, self.n_step_bias, self.n_step_variance),
                ("lambda_return", cfg.lambdas, self.lambda_bias, self.lambda_variance),
            ):
                summary = self.summary(bias[name], variance[name])
                entry[kind] = {
                    "bias": bias[name],
                    "variance_per_state": variance[name],
                    **summary,
                    "least_mse_at": minimizers(params, summary["mse"]),
                    "least_variance_at": minimizers(params, summary["variance"]),
                }
            out["estimates"][name] = entry
        return out


def value_estimates(config: BiasVarianceConfig, walk: RandomWalk) -> dict[str, np.ndarray]:
    """The fixed estimates named in ``config.estimates``, each ``(n_states,)``."""
    _check_config(config, BiasVarianceConfig)
    if not isinstance(walk, RandomWalk):
        raise fail("walk", "a RandomWalk", walk)
    truth = walk.true_values()
    noise_seed = np.random.SeedSequence(config.seed).spawn(walk.n_states + 1)[-1]
    noise = config.noise_scale * np.random.default_rng(noise_seed).standard_normal(truth.size)
    known = {"zero": np.zeros_like(truth), "perturbed": truth + noise, "true": truth}
    unknown = set(config.estimates) - set(known)
    if unknown:
        raise ValueError(f"unknown estimates {sorted(unknown)}; known are {sorted(known)}")
    return {name: known[name] for name in config.estimates}


def start_returns(
    batch: EpisodeBatch, V: np.ndarray, ns: tuple, lambdas: tuple, gamma: float = 1.0
) -> tuple[np.ndarray, np.ndarray]:
    r"""All :math:`G^{(n)}_0` and :math:`G^\lambda_0` of a batch, as weighted TD-error sums.

    With ``V`` fixed, :math:`\delta_t = R_{t+1} + \gamma V(S_{t+1}) - V(S_t)` telescopes:
    :math:`G_{0:n} = V(S_0) + \sum_{t<n} \gamma^t \delta_t` and
    :math:`G^\lambda_0 = V(S_0) + \sum_t (\gamma\lambda)^t \delta_t` (proved in the report).
    Both sums are taken in a fixed sequential order (a cumulative sum, a backward recursion),
    not by a BLAS product whose rounding may vary from run to run, so the same seed gives the
    same bits. ``V`` is ``(S,)`` with terminal entry 0. Returns ``(B, len(ns))`` and
    ``(B, len(lambdas))``.
    """
    if not isinstance(batch, EpisodeBatch):
        raise fail("batch", "an EpisodeBatch (from pad_episodes)", batch)
    V = as_array(V, "V", ndim=1)
    if batch.states.max() >= V.size or V[batch.states[:, -1]].any():
        raise ValueError(
            f"V must cover every state of the batch (0 .. {int(batch.states.max())}) and be 0 "
            f"at the terminal state, got {V.size} values"
        )
    ns = as_int_sequence(ns, "ns", minimum=1)
    lambdas = as_float_sequence(lambdas, "lambdas", low=0.0, high=1.0)
    gamma = as_float(gamma, "gamma", low=0.0, high=1.0)
    L = batch.max_length
    values = V[batch.states]  # (B, L + 1)
    delta = batch.rewards + gamma * values[:, 1:] - values[:, :-1]  # 0 over the padding
    partial = np.cumsum(gamma ** np.arange(L) * delta, axis=1)  # partial[:, k] = sum_{t<=k}
    G_n = values[:, :1] + partial[:, np.minimum(np.asarray(ns), L) - 1]
    decay = gamma * np.asarray(lambdas, dtype=float)
    acc = np.zeros((delta.shape[0], decay.size))
    for t in range(L - 1, -1, -1):
        acc = delta[:, t, None] + decay * acc
    return G_n, values[:, :1] + acc


def _check_config(config: Any, cls: type) -> None:
    if not isinstance(config, cls):
        raise fail("config", f"a {cls.__name__}", config)


def run_bias_variance(config: BiasVarianceConfig = BiasVarianceConfig()) -> BiasVarianceResult:
    """Sample ``n_samples`` episodes from every start state; measure bias and variance."""
    _check_config(config, BiasVarianceConfig)
    walk = RandomWalk(config.n_states, left_reward=-1.0, right_reward=1.0)
    truth = walk.true_values()
    estimates = value_estimates(config, walk)
    tables = {k: np.append(v, 0.0) for k, v in estimates.items()}  # terminal entry 0
    seeds = np.random.SeedSequence(config.seed).spawn(walk.n_states + 1)[:-1]
    shape_n, shape_l = (len(config.ns), walk.n_states), (len(config.lambdas), walk.n_states)
    nb = {k: np.empty(shape_n) for k in estimates}
    nv = {k: np.empty(shape_n) for k in estimates}
    lb = {k: np.empty(shape_l) for k in estimates}
    lv = {k: np.empty(shape_l) for k in estimates}
    for s in range(walk.n_states):
        batch = pad_episodes(walk.episodes(np.random.default_rng(seeds[s]), config.n_samples, s))
        for name, V in tables.items():
            Gn, Gl = start_returns(batch, V, config.ns, config.lambdas, walk.gamma)
            nb[name][:, s] = Gn.mean(axis=0) - truth[s]
            nv[name][:, s] = Gn.var(axis=0, ddof=1)
            lb[name][:, s] = Gl.mean(axis=0) - truth[s]
            lv[name][:, s] = Gl.var(axis=0, ddof=1)
    return BiasVarianceResult(config, truth, estimates, nb, nv, lb, lv)
