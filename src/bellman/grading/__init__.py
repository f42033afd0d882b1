"""Grading a student's answers to the assignment with the project's own checks.

A submission is a folder with ``answers.json`` (the answer key's keys, any subset) and,
optionally, ``policy.py`` (a greedy CartPole-v1 agent, ``act(observation) -> int``).
``make grade SUBMISSION=<folder>`` (``python -m bellman.grading grade``, :mod:`.session`)
copies the folder read-only (:mod:`.folder`), reads it (:mod:`.submission`), grades each part
(:mod:`.parts`) against the key computed here from the model (:mod:`.key`), recognising common
mistakes (:mod:`.diagnose`), and plays CartPole-v1 itself against the student's policy, which
runs in a process the operating system contains (:mod:`.sandbox`, :mod:`.protocol`,
:mod:`.containment`, :mod:`.policy_runner`). Points live in ``weights.toml``
(:mod:`.config`); the result is written in Gradescope's format (:mod:`.gradescope`);
:mod:`.autograder` builds Gradescope's zip. See docs/submission.md.
"""
