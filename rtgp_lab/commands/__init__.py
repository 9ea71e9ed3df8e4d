"""Sub-commands of ``rtgp`` that live outside ``cli.py``: each ``cmd_NAME(args) -> int``."""
