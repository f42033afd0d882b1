"""Grading a student's answers to the assignment with the project's own checks.

A submission is a folder with ``answers.json`` (the answer key's keys, any subset) and,
optionally, ``policy.py`` (a greedy CartPole-v1 agent, ``act(observation) -> int``).
``make grade SUBMISSION=<folder>`` runs the pytest suite :mod:`bellman.grading.suite`,
parametrized by the submission: one test per graded part, each comparing the answer with the
key computed here from the model (:mod:`.key`), recognising common mistakes
(:mod:`.diagnose`), and running the policy in a limited child process (:mod:`.sandbox`).
Points live in ``weights.toml``; the result is written in Gradescope's format
(:mod:`.gradescope`). See docs/submission.md.
"""
