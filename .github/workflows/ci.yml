# Hosted CI: the same script as every other CI run (.ci/run): `make test` with each supported
# Python found (3.11, 3.12, 3.13 are set up here), then `make report`. On Ubuntu the job is not
# root, so TeX Live is installed here first (the Makefile installs it itself only as root).
name: ci
on:
  push:
  pull_request:
jobs:
  ci:
    runs-on: ubuntu-24.04
    timeout-minutes: 45
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: |
            3.11
            3.12
            3.13
      - name: TeX Live
        run: |
          sudo apt-get update -qq
          sudo apt-get install -y -qq --no-install-recommends texlive-latex-base \
            texlive-latex-recommended texlive-latex-extra texlive-science \
            texlive-fonts-recommended lmodern latexmk
      - name: .ci/run
        run: bash .ci/run
      - uses: actions/upload-artifact@v4
        if: always()
        with:
          name: report
          path: |
            build/report.pdf
            build/results.json
            build/notebooks/*.html
          if-no-files-found: ignore
