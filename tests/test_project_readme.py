"""The README's example runs and does what it says."""

import re

from fixtures_paths import REPO


def test_readme_example_converges(capsys):
    text = (REPO / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "README.md has no python example"
    namespace = {}
    exec(compile(blocks[0], "README.md", "exec"), namespace)
    assert namespace["np"].linalg.norm(namespace["error"]) < 1e-3
    assert "‖e‖ after 15 s" in capsys.readouterr().out


def test_readme_composed_loop_converges(capsys):
    text = (REPO / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) >= 2, "README.md has no drake_vs.loops example"
    namespace = {}
    exec(compile(blocks[1], "README.md", "exec"), namespace)
    run = namespace["run"]
    assert run.status == "converged"
    assert run.trace["e_norm"][-1] < 1e-6
    assert "converged after" in capsys.readouterr().out


def test_readme_names_the_two_commands():
    text = (REPO / "README.md").read_text()
    assert "make demo" in text and "make test" in text
