"""Every ```python block of README.md and docs/python.md runs as written, so the examples a new
user copies stay true. Each block runs alone in a fresh namespace from the repository root (a
block must carry its own imports); a block that raises fails the test, naming the file and line.
Its printed output must not be empty: an example that shows nothing teaches nothing."""

import contextlib
import io
import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[4]
DOCS = ["README.md", "docs/python.md"]
FENCE = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def blocks():
    for rel in DOCS:
        text = (REPO / rel).read_text()
        for m in FENCE.finditer(text):
            line = text.count("\n", 0, m.start()) + 1
            yield pytest.param(rel, line, m.group(1), id=f"{rel}:{line}")


def test_the_docs_have_python_examples():
    found = {rel for rel, _, _ in (p.values for p in blocks())}
    assert found == set(DOCS), f"no ```python block in {set(DOCS) - found}"


@pytest.mark.parametrize("rel,line,code", list(blocks()))
def test_doc_example_runs(rel, line, code, monkeypatch):
    monkeypatch.chdir(REPO)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, f"{rel}:{line}", "exec"), {"__name__": "__doc_example__"})
    assert out.getvalue().strip(), f"{rel}:{line}: the example prints nothing"
