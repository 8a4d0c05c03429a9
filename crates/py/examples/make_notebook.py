"""Make a Jupyter notebook from a script with `# %%` cell markers (`# %% [markdown]` cells
have their `# ` comment prefixes removed). `--check` compares instead of writing and exits 1
when the notebook is out of date.

    python crates/py/examples/make_notebook.py crates/py/examples/isp_vs_of.py docs/python_isp_vs_of.ipynb
"""

import json
import sys


def cells(text):
    out, kind, lines = [], None, []

    def flush():
        if kind is not None:
            src = "\n".join(lines).strip("\n")
            if kind == "markdown":
                src = "\n".join(l[2:] if l.startswith("# ") else l.lstrip("#") for l in src.splitlines())
            cell = {"cell_type": kind, "metadata": {}, "source": src.splitlines(keepends=True)}
            if kind == "code":
                cell.update(execution_count=None, outputs=[])
            out.append(cell)

    for line in text.splitlines():
        if line.startswith("# %%"):
            flush()
            kind, lines = ("markdown" if "[markdown]" in line else "code"), []
        elif kind is not None:
            lines.append(line)
    flush()
    return out


def notebook(text):
    nb = {
        "cells": cells(text),
        "metadata": {
            "kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"},
            "language_info": {"name": "python"},
        },
        "nbformat": 4,
        "nbformat_minor": 4,
    }
    return json.dumps(nb, indent=1) + "\n"


def main(argv):
    check = "--check" in argv
    args = [a for a in argv if a != "--check"]
    script, target = args
    want = notebook(open(script).read())
    if check:
        have = open(target).read() if __import__("os").path.exists(target) else ""
        if have != want:
            print(f"{target} is out of date: python {__file__} {script} {target}")
            return 1
        return 0
    open(target, "w").write(want)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
