"""Reference solution of a reinforcement-learning homework (COMS 4771 HW4).

Modules, from the bottom up:

- :mod:`bellman.mdp` -- the finite MDP type and the policy-induced chain ``P_pi``, ``r_pi``.
- :mod:`bellman.planning` -- Bellman operators, policy evaluation, value and policy iteration.
- :mod:`bellman.envs` -- the gridworld, the chain of part 7, the random walks, CartPole helpers.
- :mod:`bellman.learning` -- model-free learning (Q-learning, schedules, n-step and lambda returns).
- :mod:`bellman.experiments` -- one module per study: a frozen config and ``run(config)``.
- :mod:`bellman.plots` -- figures; :mod:`bellman.reporting` -- results.json and LaTeX generation.
"""

__version__ = "1.0.0"
