"""The examples and the docs' snippets run as written."""

import os
import subprocess
import sys


def test_footprint_example_runs(tmp_path):
    example = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "python", "footprints.py")
    p = subprocess.run([sys.executable, example, "--out", str(tmp_path / "f.png")], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "wrote" in p.stdout or "level of detail" in p.stdout


DOC = os.path.join(os.path.dirname(__file__), "..", "..", "docs", "python.md")


def python_blocks():
    """The ```python blocks of docs/python.md, in order."""
    text = open(DOC).read()
    blocks, inside, current = [], False, []
    for line in text.splitlines():
        if line.strip() == "```python":
            inside, current = True, []
        elif line.strip() == "```" and inside:
            inside = False
            blocks.append("\n".join(current))
        elif inside:
            current.append(line)
    return blocks


def test_walk_through_runs_as_written(capsys):
    walk = python_blocks()[0]
    assert "tf.compare" in walk and "tf.reference" in walk
    scope = {}
    exec(compile(walk, DOC, "exec"), scope)
    assert scope["rgba"].shape == (128, 128, 4)
    assert list(scope["table"]["filter"])[:2] == ["nearest", "bilinear"]
    assert "aniso16" in capsys.readouterr().out


def test_homework_block_runs_as_written():
    import texfilter

    homework = next(b for b in python_blocks() if "fs_constant" in b)
    scope = {"tf": texfilter}
    exec(compile(homework, DOC, "exec"), scope)
    img = scope["r"].render()
    assert img.rgba8()[0, 0].tolist() == [255, 255, 255, 255]
