"""The examples of docs/python.md run as written, in order, in one namespace (the page's blocks
build on each other), in a scratch folder that sees the repository's robot files. The pusher's
block runs when `reprise_pusher` is installed (`cargo xtask python` installs it)."""

import importlib.util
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
    pusher = importlib.util.find_spec("reprise_pusher") is not None
    for block in blocks:
        if "import reprise_pusher" in block and not pusher:
            continue
        exec(compile(block, "docs/python.md", "exec"), namespace)  # noqa: S102 - our own docs
    assert namespace["learner"].done and (tmp_path / "run.json").exists()
    assert len(namespace["blob"]) == 128
    if pusher:
        assert namespace["pusher"].done and namespace["D"].shape == (1, 125, 2)
