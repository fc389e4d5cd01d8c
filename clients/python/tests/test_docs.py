"""The examples of docs/python.md run as written, in order, in one namespace (the page's blocks
build on each other), in a scratch folder that sees the repository's robot files."""

import os
import re

from conftest import ROOT


def test_the_python_page_examples_run(tmp_path, monkeypatch):
    text = (ROOT / "docs" / "python.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) >= 3
    os.symlink(ROOT / "host-sim", tmp_path / "host-sim")
    monkeypatch.chdir(tmp_path)
    namespace = {}
    for block in blocks:
        exec(compile(block, "docs/python.md", "exec"), namespace)  # noqa: S102 - our own docs
    assert namespace["learner"].done and (tmp_path / "run.json").exists()
    assert len(namespace["blob"]) == 128
