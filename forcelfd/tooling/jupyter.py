"""JupyterLab that leaves the repository clean: a save hook that strips outputs and volatile metadata.

JupyterLab's autosave writes a notebook's outputs, widget state and execution counts into the file within two
minutes, and opening a notebook can rewrite its kernelspec and ``language_info``; the committed notebooks must
hold neither (their outputs come from ``forcelfd reproduce``).  The repository's ``jupyter_server_config.py``
installs :func:`pre_save_hook` (``jupyter lab --config=jupyter_server_config.py``), so that what JupyterLab
saves is what is committed: the sources, the ``tags`` of each cell (papermill's ``parameters``), the cell ids,
and the notebook metadata reduced to the kernelspec and ``language_info.name``.  The outputs stay on screen.
"""

from __future__ import annotations

from collections.abc import Mapping

__all__ = ["KERNELSPEC", "clean_notebook", "pre_save_hook"]

#: The kernelspec every committed notebook names.
KERNELSPEC = {"display_name": "Python 3", "language": "python", "name": "python3"}


def clean_notebook(content: Mapping) -> dict:
    """A notebook (nbformat 4 as a dict) as committed: code cells without outputs or execution counts, every
    cell's metadata reduced to its ``tags``, the notebook metadata to the kernelspec (:data:`KERNELSPEC`, unless
    the notebook names another kernel) and ``language_info.name``.  ``content`` is not modified."""
    out = dict(content)
    cells = []
    for cell in content.get("cells", []):
        c = dict(cell)
        tags = (cell.get("metadata") or {}).get("tags")
        c["metadata"] = {"tags": list(tags)} if tags else {}
        if c.get("cell_type") == "code":
            c["outputs"] = []
            c["execution_count"] = None
        cells.append(c)
    out["cells"] = cells
    meta = content.get("metadata") or {}
    spec = meta.get("kernelspec") or KERNELSPEC
    lang = (meta.get("language_info") or {}).get("name", "python")
    out["metadata"] = {"kernelspec": dict(spec) if spec.get("name") != "python3" else dict(KERNELSPEC),
                       "language_info": {"name": lang}}
    return out


def pre_save_hook(model: dict, path: str = "", contents_manager=None, **kwargs) -> None:
    """Jupyter's ``ContentsManager.pre_save_hook``: clean every notebook saved (:func:`clean_notebook`), in place
    as the hook protocol requires; other files are left alone."""
    if model.get("type") != "notebook" or not isinstance(model.get("content"), Mapping):
        return
    if model["content"].get("nbformat") != 4:
        return
    model["content"] = clean_notebook(model["content"])
