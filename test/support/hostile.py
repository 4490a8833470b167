"""Helpers of the hostile-input tests (test/system/hardening/)."""

import hashlib
from pathlib import Path
import subprocess
import sys

TWIST = 'geometry_msgs/msg/TwistStamped'
BATTERY = 'sensor_msgs/msg/BatteryState'


def run(cmd, *args, timeout=120, **kwargs):
    """Run a command of the CLI with string arguments; capture its output."""
    return subprocess.run([*cmd, *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, **kwargs)


def one_line_error(result, *words):
    """
    Assert exit code 2, one line on stderr and it the error, no traceback, ``words`` in it.

    Progress lines (fit prints one per flight) go to standard output.
    """
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2, result.stderr + result.stdout
    assert len(lines) == 1 and 'error' in lines[0], result.stderr
    for word in words:
        assert str(word) in lines[0], lines[0]
    return lines[0]


def digest(path: Path) -> str:
    h = hashlib.sha256()
    for item in sorted(path.rglob('*')) if path.is_dir() else [path]:
        if item.is_file():
            h.update(item.name.encode())
            h.update(item.read_bytes())
    return h.hexdigest()


SCRIPT = Path(sys.executable).parent / 'power_estimator'
