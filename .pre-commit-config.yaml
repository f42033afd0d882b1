# pre-commit (https://pre-commit.com): `pip install pre-commit && pre-commit install`, then
# every commit is checked as `make lint` checks: ruff lint and format on src, tests, tools and
# notebooks, and notebooks committed without outputs (the check nbstripout would enforce).
repos:
  - repo: https://github.com/astral-sh/ruff-pre-commit
    rev: v0.17.7  # the ruff of requirements.lock
    hooks:
      - id: ruff-check
        types_or: [python, jupyter]
        files: ^(src|tests|tools|notebooks)/
      - id: ruff-format
        types_or: [python, jupyter]
        files: ^(src|tests|tools|notebooks)/
  - repo: local
    hooks:
      - id: notebooks-without-outputs
        name: notebooks without outputs
        entry: python tools/check_notebooks.py
        language: python
        files: ^notebooks/.*\.ipynb$
