"""Every ```python block of docs/python.md runs, in order, in one namespace (as a reader pastes them
into one session), in a temporary folder with the checkout's data/ beside it: a snippet with an
undefined name or a changed call fails here (issue 30; docs/plotting.md's blocks are run by the
plotting_docs test)."""
import os
import re
import subprocess
import sys

from conftest import SOURCE_DIR

DOC = SOURCE_DIR / "docs" / "python.md"


def python_blocks(text):
    """(heading of the section, code) of each ```python block, in order."""
    out, heading = [], "(top)"
    for m in re.finditer(r"^(#+ [^\n]*)$|^```python\n(.*?)^```", text, re.S | re.M):
        if m.group(1):
            heading = m.group(1).lstrip("# ")
        else:
            out.append((heading, m.group(2)))
    return out


def test_the_doc_has_python_blocks():
    blocks = python_blocks(DOC.read_text())
    assert len(blocks) >= 4, [h for h, _ in blocks]
    assert any(h == "Below the jobs" for h, _ in blocks)


def test_every_python_block_of_the_doc_runs(tmp_path):
    # As a script of its own (the blocks in order), so that a function a block defines is
    # __main__'s, as in a reader's script, and multiprocessing can pickle it.
    (tmp_path / "data").symlink_to(SOURCE_DIR / "data")
    script = tmp_path / "python_md.py"
    blocks = python_blocks(DOC.read_text())
    assert blocks
    parts = [f"# ---- docs/python.md block {i + 1}: {heading}\n{code}" for i, (heading, code) in enumerate(blocks)]
    script.write_text("\n".join(parts))
    p = subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True, text=True,
                       env=os.environ, timeout=600)
    assert p.returncode == 0, f"a block of docs/python.md failed (the script's line says which):\n{p.stderr}"
    assert sorted(f.name for f in tmp_path.iterdir()) == ["data", "python_md.py"], "a snippet left files behind"
