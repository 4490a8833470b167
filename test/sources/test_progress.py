"""Progress bars of replay and fit: on a terminal only."""

import subprocess

from support.sample_flights import sample_bags


def _stderr_on_a_terminal(command):
    """Run ``command`` with stderr on a pseudo-terminal of 80 columns; return (rc, bytes)."""
    import fcntl
    import os
    import pty
    import struct
    import termios
    primary, secondary = pty.openpty()
    # A bare pty has 0 columns, where tqdm draws an empty bar.
    fcntl.ioctl(secondary, termios.TIOCSWINSZ, struct.pack('HHHH', 24, 80, 0, 0))
    try:
        done = subprocess.run(command, stdout=subprocess.PIPE, stderr=secondary, timeout=120)
        os.close(secondary)
        secondary = -1
        chunks = []
        while True:
            try:
                chunk = os.read(primary, 65536)
            except OSError:  # the terminal closed
                break
            if not chunk:
                break
            chunks.append(chunk)
    finally:
        if secondary >= 0:
            os.close(secondary)
        os.close(primary)
    return done.returncode, b''.join(chunks)


def test_progress_bar_on_a_terminal_only(repo_root, tmp_path, uav_power_cmd):
    bag = sample_bags(repo_root)[110]
    params = str(repo_root / 'config' / 'dji_matrice100.yaml')
    command = [*uav_power_cmd, 'replay', str(bag), '--params', params, '--csv']
    piped = subprocess.run([*command, str(tmp_path / 'a.csv')], capture_output=True,
                           text=True, timeout=120)
    assert piped.returncode == 0 and 'msg/s' not in piped.stderr and '%|' not in piped.stderr
    code, terminal = _stderr_on_a_terminal([*command, str(tmp_path / 'b.csv')])
    assert code == 0
    assert b'flight_110: ' in terminal and b'%|' in terminal


def test_fit_shows_a_progress_bar_on_a_terminal(repo_root, tmp_path, uav_power_cmd):
    bag = sample_bags(repo_root)[20]
    code, terminal = _stderr_on_a_terminal(
        [*uav_power_cmd, 'fit', str(bag), '--params',
         str(repo_root / 'config' / 'dji_matrice100_base.yaml'), '--out',
         str(tmp_path / 'f.yaml')])
    assert code == 0
    assert b'flight_020: ' in terminal and b'%|' in terminal
