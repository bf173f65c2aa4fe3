"""Tiny notebook builder: cells from a list of (kind, source)."""
import nbformat, textwrap

def md(s): return nbformat.v4.new_markdown_cell(textwrap.dedent(s).strip("\n"))
def code(s, hidden=False):
    c = nbformat.v4.new_code_cell(textwrap.dedent(s).strip("\n"))
    if "NBVAL_RAISES_EXCEPTION" in s:
        c.metadata["tags"] = ["raises-exception"]
    if hidden:
        c.metadata["jupyter"] = {"source_hidden": True, "outputs_hidden": True}   # folded: the answer too
        c.metadata["tags"] = ["solution"]
    return c
def write(path, cells):
    nb = nbformat.v4.new_notebook()
    nb.cells = cells
    nb.metadata = {"kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"},
                   "language_info": {"name": "python"}}
    nbformat.write(nb, path)
