"""Make a Jupyter notebook from a script with `# %%` cell markers (`# %% [markdown]` cells
have their `# ` comment prefixes removed). `--execute` runs the code cells in order (one
namespace, in a temporary directory, no Jupyter needed) and stores what each printed and the
matplotlib figures it left open as inline PNG outputs. `--check` compares the cells' sources
instead of writing (outputs are not compared) and exits 1 when the notebook is out of date.

    python crates/py/examples/make_notebook.py --execute crates/py/examples/isp_vs_of.py docs/python_isp_vs_of.ipynb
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


def execute(nb, name):
    """Run the code cells of `nb` in order and fill in their outputs."""
    import base64
    import contextlib
    import io
    import os
    import tempfile

    ns = {"__name__": "__main__"}
    argv, cwd = sys.argv, os.getcwd()
    count = 0
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)
        sys.argv = [name]
        try:
            for cell in nb["cells"]:
                if cell["cell_type"] != "code":
                    continue
                count += 1
                buf = io.StringIO()
                with contextlib.redirect_stdout(buf):
                    exec(compile("".join(cell["source"]), f"{name} cell {count}", "exec"), ns)
                outputs = []
                if buf.getvalue():
                    outputs.append({"name": "stdout", "output_type": "stream", "text": buf.getvalue().splitlines(keepends=True)})
                plt = sys.modules.get("matplotlib.pyplot")
                for k in plt.get_fignums() if plt else []:
                    png = io.BytesIO()
                    plt.figure(k).savefig(png, format="png", dpi=80)
                    plt.close(k)
                    outputs.append(
                        {
                            "data": {"image/png": base64.b64encode(png.getvalue()).decode(), "text/plain": ["<Figure>"]},
                            "metadata": {},
                            "output_type": "display_data",
                        }
                    )
                cell["execution_count"] = count
                cell["outputs"] = outputs
        finally:
            os.chdir(cwd)
            sys.argv = argv


def sources(text):
    """What --check compares: each cell's kind and source."""
    return [(c["cell_type"], "".join(c["source"])) for c in json.loads(text)["cells"]]


def main(argv):
    import os

    check = "--check" in argv
    run = "--execute" in argv
    args = [a for a in argv if a not in ("--check", "--execute")]
    script, target = args
    want = notebook(open(script).read())
    if check:
        have = open(target).read() if os.path.exists(target) else ""
        if not have or sources(have) != sources(want):
            print(f"{target} is out of date: python {__file__} --execute {script} {target}")
            return 1
        return 0
    if run:
        nb = json.loads(want)
        execute(nb, os.path.basename(script))
        want = json.dumps(nb, indent=1) + "\n"
    open(target, "w").write(want)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
