"""The launch file, the diagnostics aggregator's file and the layouts name what exists."""

import ast
import json
from pathlib import Path
import re
import xml.etree.ElementTree as ElementTree

import pytest
from rclpy.parameter import Parameter

from uav_power_estimator.core.config import read_parameter_file
from uav_power_estimator.ros.node import PowerEstimatorNode

pytestmark = [pytest.mark.ros, pytest.mark.slow, pytest.mark.usefixtures('ros_context')]

ROOT = Path(__file__).resolve().parents[2]
LAUNCH = ROOT / 'launch' / 'power_estimator.launch.py'


def _launch_constants():
    """Return the launch file's module-level literals (it imports launch, not here)."""
    tree = ast.parse(LAUNCH.read_text(encoding='utf-8'))
    constants = {}
    for node in tree.body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1 and \
                isinstance(node.targets[0], ast.Name):
            try:
                constants[node.targets[0].id] = ast.literal_eval(node.value)
            except ValueError:
                pass
    assert any(isinstance(node, ast.FunctionDef) and node.name == 'generate_launch_description'
               for node in tree.body)
    return constants


@pytest.fixture()
def node_graph(repo_root):
    """Return the topics a node with the shipped file publishes and subscribes to."""
    values = read_parameter_file(repo_root / 'config' / 'dji_matrice100.yaml')
    values['use_wind'] = True
    node = PowerEstimatorNode(parameter_overrides=[Parameter(k, value=v)
                                                   for k, v in values.items()])
    try:
        published = {name for name, _ in node.get_publisher_names_and_types_by_node(
            node.get_name(), node.get_namespace())}
        subscribed = {name for name, _ in node.get_subscriber_names_and_types_by_node(
            node.get_name(), node.get_namespace())}
    finally:
        node.destroy_node()
    return published, subscribed


def test_the_launch_file_names_what_exists(node_graph):
    constants = _launch_constants()
    setup = (ROOT / 'setup.py').read_text(encoding='utf-8')
    assert f"'{constants['EXECUTABLE']} = " in setup
    assert (ROOT / 'config' / constants['DEFAULT_PARAMS']).is_file()
    assert "glob('launch/*.launch.py')" in setup
    _, subscribed = node_graph
    for source, remaps in constants['REMAPS'].items():
        for ours, theirs in remaps:
            assert f'/{ours}' in subscribed, (source, ours)
            assert theirs.startswith('/'), (source, theirs)
    # The mavros and ArduPilot remaps are the documented commands' remaps.
    recipes = (ROOT / 'docs' / 'flight_controllers.md').read_text(encoding='utf-8')
    documented = set(re.findall(r'-r (\w+):=(/[\w/]+)', recipes))
    for source in ('mavros', 'ardupilot'):
        assert set(constants['REMAPS'][source]) <= documented, source


def test_the_xml_launch_file_is_the_python_one_s_twin():
    constants = _launch_constants()
    xml = ElementTree.parse(ROOT / 'launch' / 'power_estimator.launch.xml').getroot()
    setup = (ROOT / 'setup.py').read_text(encoding='utf-8')
    assert "glob('launch/*.launch.xml')" in setup
    arguments = [(a.get('name'), a.get('default'), a.get('description'))
                 for a in xml.findall('arg')]
    share = f"$(find-pkg-share {constants['PACKAGE']})/config/{constants['DEFAULT_PARAMS']}"
    assert arguments == [(name, share if name == 'params_file' else default, description)
                         for name, default, description in constants['ARGUMENTS']]
    nodes = xml.findall('node')
    assert len(nodes) == len(constants['REMAPS'])
    python = LAUNCH.read_text(encoding='utf-8')
    keys = re.findall(r"'(\w+)': LaunchConfiguration\('(\w+)'\)", python)
    for node, (source, remaps) in zip(nodes, constants['REMAPS'].items()):
        assert (node.get('pkg'), node.get('exec'), node.get('name')) == (
            constants['PACKAGE'], constants['EXECUTABLE'], constants['EXECUTABLE'])
        assert node.get('namespace') == '$(var namespace)'
        assert f"== \\'{source}\\'" in node.get('if'), node.get('if')
        assert [(r.get('from'), r.get('to')) for r in node.findall('remap')] == list(remaps)
        params = node.findall('param')
        assert params[0].get('from') == '$(var params_file)'
        assert [(p.get('name'), p.get('value')) for p in params[1:]] == [
            (key, f'$(var {argument})') for key, argument in keys]


def test_the_launch_arguments_are_the_documented_ones():
    names = [name for name, _, _ in _launch_constants()['ARGUMENTS']]
    node_doc = (ROOT / 'docs' / 'node.md').read_text(encoding='utf-8')
    table = node_doc.split('**Launch.**', 1)[1].split('**Diagnostics aggregator.**', 1)[0]
    assert re.findall(r'^\| `(\w+)` \|', table, flags=re.MULTILINE) == names


def test_the_layouts_plot_topics_the_node_publishes_or_its_mavros_inputs(node_graph):
    published, _ = node_graph
    inputs = {theirs for _, theirs in _launch_constants()['REMAPS']['mavros']}
    foxglove = json.loads((ROOT / 'config' / 'ros' / 'foxglove_power.json').read_text())
    paths = [path['value'] for panel in foxglove['configById'].values()
             for path in panel['paths']]
    plotjuggler = ElementTree.parse(ROOT / 'config' / 'ros' / 'plotjuggler_power.xml')
    curves = [curve.get('name') for curve in plotjuggler.iter('curve')]
    assert paths and curves
    for topic in [p.rsplit('.', 1)[0] for p in paths] + [c.rsplit('/', 1)[0] for c in curves]:
        assert topic in published or topic in inputs, topic
    # Both lay out the same series.
    assert sorted(p.replace('.', '/') for p in paths) == sorted(curves)


def test_the_aggregator_groups_the_nodes_status_under_power(repo_root):
    import yaml
    document = yaml.safe_load((ROOT / 'config' / 'ros' / 'diagnostics_aggregator.yaml')
                              .read_text())
    power = document['analyzers']['ros__parameters']['power']
    assert power['path'] == 'Power'
    assert power['type'] == 'diagnostic_aggregator/GenericAnalyzer'
    values = read_parameter_file(repo_root / 'config' / 'paper_table1.yaml')
    node = PowerEstimatorNode(parameter_overrides=[Parameter(k, value=v)
                                                   for k, v in values.items()])
    try:
        name = node.diagnostic_status().name  # what the node publishes on /diagnostics
    finally:
        node.destroy_node()
    assert any(part in name for part in power['contains']), name


def test_an_interrupt_while_the_params_scratch_is_made_leaves_nothing(tmp_path, monkeypatch):
    # The node's checked copies of its parameter files go in a scratch folder: named first
    # and made inside the clean-up (tempfile.mkdtemp gave its name only once made, and a
    # Ctrl-C landing in between left it in the temporary folder).
    import os
    import tempfile
    from uav_power_estimator.ros.args import prepare
    monkeypatch.setattr(tempfile, 'tempdir', str(tmp_path))
    real_mkdir = os.mkdir

    def mkdir_then_interrupted(path, *args, **kwargs):
        real_mkdir(path, *args, **kwargs)
        raise KeyboardInterrupt
    monkeypatch.setattr(os, 'mkdir', mkdir_then_interrupted)
    with pytest.raises(KeyboardInterrupt):
        prepare(['power_estimator', '--ros-args', '--params-file',
                 str(ROOT / 'config' / 'paper_table1.yaml')])
    assert list(tmp_path.iterdir()) == []
