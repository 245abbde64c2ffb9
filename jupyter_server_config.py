# JupyterLab for this repository: `jupyter lab --config=jupyter_server_config.py` (README, "Explore in
# JupyterLab").  Every notebook it saves is stripped of outputs, execution counts and volatile metadata
# (forcelfd.tooling.jupyter.pre_save_hook), so working in JupyterLab leaves `git status` clean.
c = get_config()  # noqa: F821 - provided by Jupyter when it reads this file
c.FileContentsManager.pre_save_hook = "forcelfd.tooling.jupyter.pre_save_hook"
