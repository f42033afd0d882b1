"""What the notebook runner and save_figure leave behind: figure records, clean outputs.

Each figure's "Made by" in the report comes from the record save_figure writes beside the PDF;
executed notebooks must not carry the checkout's absolute path.
"""

from __future__ import annotations

import json

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from bellman import paths  # noqa: E402
from bellman.plots import style  # noqa: E402
from bellman.reporting import figures, run_notebook  # noqa: E402
from bellman.reporting.sections import figures as figures_section  # noqa: E402


@pytest.fixture
def figure_dir(tmp_path, monkeypatch):
    monkeypatch.setattr(paths, "FIGURES", tmp_path)
    return tmp_path


def _save(name):
    fig, ax = plt.subplots()
    ax.plot([0, 1], [1, 0])
    try:
        return style.save_figure(fig, name)
    finally:
        plt.close(fig)


def test_save_figure_records_the_notebook_named_by_the_runner(figure_dir, monkeypatch):
    monkeypatch.setenv("BELLMAN_NOTEBOOK", "q3_policy_evaluation.ipynb")
    monkeypatch.delenv("JPY_SESSION_NAME", raising=False)
    out = _save("demo_values")
    assert out == figure_dir / "demo_values.pdf" and out.is_file()
    record = json.loads((figure_dir / "demo_values.json").read_text())
    assert record == {"figure": "demo_values", "notebook": "q3_policy_evaluation.ipynb"}
    assert figures.figure_records(figure_dir) == {"demo_values": "q3_policy_evaluation.ipynb"}


def test_save_figure_in_jupyter_takes_the_session_name(figure_dir, monkeypatch):
    monkeypatch.delenv("BELLMAN_NOTEBOOK", raising=False)
    monkeypatch.setenv("JPY_SESSION_NAME", "/home/u/bellman/notebooks/ec_random_walks.ipynb")
    _save("demo_rms")
    assert figures.figure_records(figure_dir) == {"demo_rms": "ec_random_walks.ipynb"}


def test_figure_outside_a_notebook_has_no_notebook_and_no_macro(figure_dir, monkeypatch):
    monkeypatch.delenv("BELLMAN_NOTEBOOK", raising=False)
    monkeypatch.delenv("JPY_SESSION_NAME", raising=False)
    _save("loose")
    records = figures.figure_records(figure_dir)
    assert records == {"loose": None}
    tex = figures_section.render({"provenance": {"figures": records}})["figures_macros.tex"]
    assert "loose" not in tex


def test_pdf_without_record_is_refused(figure_dir):
    (figure_dir / "stray.pdf").write_bytes(b"%PDF-1.4\n")
    with pytest.raises(ValueError, match="stray.pdf has no record"):
        figures.figure_records(figure_dir)


def test_one_macro_per_figure_names_its_notebook():
    records = {"q6_bound": "q6_optimal_gridworld.ipynb", "q3_values": "q3_policy_evaluation.ipynb"}
    tex = figures_section.render({"provenance": {"figures": records}})["figures_macros.tex"]
    assert "\\@namedef{bellmanfig@q3_values}{q3_policy_evaluation.ipynb}" in tex
    assert "\\@namedef{bellmanfig@q6_bound}{q6_optimal_gridworld.ipynb}" in tex
    with pytest.raises(ValueError, match="figure record"):
        figures_section.render({"provenance": {"figures": {"a b": "x.ipynb"}}})


def test_runner_writes_the_checkout_path_as_relative():
    root = "/home/someone/bellman"
    outputs = [
        {
            "output_type": "execute_result",
            "data": {"text/plain": f"PosixPath('{root}/build/x.pdf')"},
        },
        {"output_type": "stream", "name": "stdout", "text": f"cwd {root}\n"},
    ]
    clean = run_notebook.scrub_paths(outputs, root)
    assert clean[0]["data"]["text/plain"] == "PosixPath('./build/x.pdf')"
    assert clean[1]["text"] == "cwd .\n"
    assert root not in json.dumps(clean)


def test_kernel_env_puts_the_venv_kernels_first_and_names_the_notebook(monkeypatch):
    monkeypatch.setenv("JUPYTER_PATH", "/elsewhere")
    env = run_notebook.kernel_env("q7_q_learning.ipynb")
    first, rest = env["JUPYTER_PATH"].split(":", 1)
    assert first.endswith("share/jupyter") and rest == "/elsewhere"
    assert env["BELLMAN_NOTEBOOK"] == "q7_q_learning.ipynb"
