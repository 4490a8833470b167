"""
Pure core: airframe parameters, the paper's power models, fitting forms, baselines.

Nothing below this package imports rclpy, so it runs and is tested with plain pytest. The
modules of the per-message path run compiled when setup.py could compile them and their
sources have not changed since (:mod:`.compiled`).
"""

from .compiled import install as _install

_install(__name__)
