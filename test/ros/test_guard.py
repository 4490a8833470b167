"""The one guard of the node's callbacks (plain pytest: the guard needs no rclpy)."""

import ast
from pathlib import Path

from uav_power_estimator.ros.guard import guarded

ROS = Path(__file__).resolve().parents[2] / 'uav_power_estimator' / 'ros'


def test_a_guarded_callback_passes_its_arguments_and_reports_what_it_raises():
    seen, reports = [], []

    def callback(msg):
        if msg == 'bad':
            raise ValueError('no good')
        seen.append(msg)

    run = guarded('velocity callback', callback, lambda what, error: reports.append(
        (what, type(error).__name__, str(error))))
    assert run('ok') is None and seen == ['ok']
    assert run('bad') is None
    assert reports == [('velocity callback', 'ValueError', 'no good')]
    assert run.__name__ == 'callback'


def test_no_callback_of_ros_catches_for_itself():
    # Every subscription and timer goes through guard.py; the bag player counts the
    # messages rclpy cannot deserialize.
    catching = {}
    for path in ROS.glob('*.py'):
        for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
            if isinstance(node, ast.ExceptHandler) and isinstance(node.type, ast.Name) and \
                    node.type.id == 'Exception':
                catching.setdefault(path.name, []).append(node.lineno)
    assert set(catching) == {'guard.py', 'player.py'}, catching
