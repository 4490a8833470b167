"""
The layers of the package, read from every module's imports (an AST walk, no import).

The floors, top to bottom: ``cli`` -> ``ros``, ``jobs``, ``datasets`` -> ``sources`` ->
``core``. No arrow runs back up, and the folder a file is in tells which libraries it may
import.
"""

import ast
from pathlib import Path
from typing import Dict, List, Set, Tuple

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / 'uav_power_estimator'
NAME = PACKAGE.name
#: Libraries that do I/O or need a ROS install, which the pure core never imports.
IO_LIBRARIES = {'rclpy', 'rosbags', 'pyulog', 'pymavlink', 'dask', 'distributed',
                'matplotlib', 'tqdm', 'pyarrow', 'px4_msgs', 'threadpoolctl'}
#: ROS message packages: only ros/ handles ROS message classes.
ROS_LIBRARIES = {'rclpy', 'px4_msgs', 'std_msgs', 'geometry_msgs', 'sensor_msgs', 'nav_msgs',
                 'diagnostic_msgs', 'rcl_interfaces', 'std_srvs', 'builtin_interfaces'}
#: What each floor may import of the package (besides itself): the arrows go down only.
MAY_IMPORT = {
    'core': {'core'},
    'sources': {'core', 'sources'},
    'datasets': {'core', 'sources', 'datasets'},
    'jobs': {'core', 'sources', 'jobs'},
    'ros': {'core', 'sources', 'ros'},
    'cli': {'core', 'sources', 'jobs', 'ros', 'datasets', 'cli'},
    'entry.py': {'cli', 'ros', 'core'},
    '__init__.py': set(),
}


def _module_name(path: Path) -> List[str]:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix('').parts)
    return parts[:-1] if parts[-1] == '__init__' else parts


def imports_of(path: Path, source: str = '') -> Set[Tuple[str, ...]]:
    """
    Return every module a file imports, resolved to absolute dotted parts.

    :param path: a module of the package (where it is, for its relative imports).
    :param source: its text, if not the file's.
    :returns: each imported module (``from x import y`` gives x, and x.y when y is one of
        the package's modules).
    """
    here = _module_name(path)
    package = here if path.name == '__init__.py' else here[:-1]
    found: Set[Tuple[str, ...]] = set()
    text = source or path.read_text(encoding='utf-8')
    for node in ast.walk(ast.parse(text, str(path))):
        if isinstance(node, ast.Import):
            found.update(tuple(alias.name.split('.')) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = package[:len(package) - node.level + 1] if node.level else []
            target = tuple(base + (node.module.split('.') if node.module else []))
            found.add(target)
            for alias in node.names:
                candidate = PACKAGE.parent.joinpath(*target, alias.name)
                if candidate.with_suffix('.py').is_file() or candidate.is_dir():
                    found.add(target + (alias.name,))
    return found


def _floor(path: Path) -> str:
    rel = path.relative_to(PACKAGE)
    return rel.parts[0]


def _modules() -> Dict[Path, Set[Tuple[str, ...]]]:
    return {path: imports_of(path) for path in sorted(PACKAGE.rglob('*.py'))}


MODULES = _modules()


def test_the_walk_sees_relative_and_absolute_imports():
    node = PACKAGE / 'ros' / 'node.py'
    assert ('rclpy',) in MODULES[node]
    assert (NAME, 'core', 'estimator') in MODULES[node]
    assert (NAME, 'ros', 'args') in MODULES[node]  # from . import args as ros_args
    assert (NAME, 'sources', 'px4_samples') in MODULES[PACKAGE / 'sources' / 'logs' / 'ulog.py']


@pytest.mark.parametrize('path', sorted(MODULES), ids=lambda p: str(p.relative_to(PACKAGE)))
def test_each_floor_imports_only_the_floors_below(path):
    floor = _floor(path)
    allowed = MAY_IMPORT[floor]
    wrong = sorted('.'.join(target) for target in MODULES[path]
                   if target[0] == NAME and len(target) > 1 and target[1] not in allowed)
    assert not wrong, f'{path.relative_to(PACKAGE)} ({floor}/) imports {wrong}'


def test_the_core_is_pure():
    """core/ imports nothing outside itself and no I/O or ROS library."""
    offences = {str(path.relative_to(PACKAGE)): sorted(
        '.'.join(t) for t in targets if t[0] in IO_LIBRARIES | ROS_LIBRARIES)
        for path, targets in MODULES.items() if _floor(path) == 'core'}
    assert not {k: v for k, v in offences.items() if v}


def test_only_ros_imports_rclpy_and_ros_messages():
    offences = {str(path.relative_to(PACKAGE)): sorted(
        '.'.join(t) for t in targets if t[0] in ROS_LIBRARIES)
        for path, targets in MODULES.items() if _floor(path) != 'ros'}
    assert not {k: v for k, v in offences.items() if v}


def test_the_command_line_holds_no_logic_a_job_lacks():
    """cli/ parses, checks and prints: the arithmetic (numpy, scipy) lives in jobs/ or core/."""
    offences = {str(path.relative_to(PACKAGE)): sorted(
        '.'.join(t) for t in targets if t[0] in {'numpy', 'scipy', 'pandas'})
        for path, targets in MODULES.items() if _floor(path) == 'cli'}
    assert not {k: v for k, v in offences.items() if v}


def test_bags_and_logs_never_import_each_other():
    """One module, sources/flights.py, knows both; neither folder knows the other."""
    for path, targets in MODULES.items():
        rel = path.relative_to(PACKAGE).parts
        for mine, other in (('bags', 'logs'), ('logs', 'bags')):
            if rel[:2] == ('sources', mine):
                assert not [t for t in targets if t[:3] == (NAME, 'sources', other)], path


def test_no_two_modules_share_a_name_with_different_jobs():
    """A module's name says its job: the same name in two folders is one thing twice."""
    names: Dict[str, List[str]] = {}
    for path in MODULES:
        if path.name != '__init__.py':
            names.setdefault(path.stem, []).append(str(path.relative_to(PACKAGE)))
    # cli/<command>.py parses the arguments of the job of the same name (one job, two
    # layers), and sources/bags/ and sources/logs/ hold the same job for two formats.
    twice = {}
    for name, where in names.items():
        others = [w for w in where if not w.startswith('cli/')]
        formats = {f'sources/bags/{name}.py', f'sources/logs/{name}.py'}
        if len(others) > 1 and not set(others) <= formats:
            twice[name] = where
    assert not twice


def test_a_violation_is_caught():
    """The walk is not blind: a core module importing rclpy or the node is found."""
    targets = imports_of(PACKAGE / 'core' / 'probe.py',
                         'import rclpy\nfrom ..ros.node import main\n')
    assert ('rclpy',) in targets
    assert (NAME, 'ros', 'node') in targets


#: The parameter code: the table, the loader and the settings classes, which turn the
#: flat ``{name: value}`` of a file into typed settings, and the writers of files.
PARAMETER_CODE = {'core/parameters.py', 'core/config.py', 'core/namespaces.py'}
#: Raw reads outside it, each with its reason.
RAW_READS_ALLOWED = {
    ('jobs/fit.py', 'airframe.payload_kg'):
        "the fitted file keeps the base file's own payload, not a --param override's"}


def raw_parameter_reads(source: str, names: Set[str]) -> List[Tuple[int, str]]:
    """
    Return where a source reads a parameter by its name: ``x['name']`` or ``x.get('name')``.

    :param names: the parameter names (and namespace prefixes, ending in ``.``, that an
        f-string's literal start may begin with).
    """
    prefixes = tuple(name for name in names if name.endswith('.'))

    def is_parameter(node: ast.AST) -> str:
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            return node.value if node.value in names else ''
        if isinstance(node, ast.JoinedStr) and node.values and \
                isinstance(node.values[0], ast.Constant) and \
                str(node.values[0].value).startswith(prefixes):
            return str(node.values[0].value) + '...'
        return ''

    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Subscript) and isinstance(node.ctx, ast.Load):
            if isinstance(node.value, ast.Name) and node.value.id == 'PARAMETERS_BY_NAME':
                continue  # the table's entry of a name, not its value
            name = is_parameter(node.slice)
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and \
                node.func.attr == 'get' and node.args:
            name = is_parameter(node.args[0])
        else:
            continue
        if name:
            found.append((node.lineno, name))
    return found


def _parameter_names() -> Set[str]:
    from uav_power_estimator.core.parameters import ALL_PARAMETERS
    names = {spec.name for spec in ALL_PARAMETERS}
    return names | {name.split('.')[0] + '.' for name in names if '.' in name}


def test_a_parameter_is_read_one_way_as_a_typed_setting():
    names = _parameter_names()
    raw = {f'{path.relative_to(PACKAGE)}:{line}: {name}'
           for path in MODULES if str(path.relative_to(PACKAGE)) not in PARAMETER_CODE
           for line, name in raw_parameter_reads(path.read_text(encoding='utf-8'), names)
           if (str(path.relative_to(PACKAGE)), name) not in RAW_READS_ALLOWED}
    assert not raw, sorted(raw)


def test_a_raw_parameter_read_is_caught():
    names = _parameter_names()
    source = ("a = config.values['learning.enabled']\n"
              "b = values.get('battery.energy_wh', 0)\n"
              "c = values[f'model.forward.c{i}']\n"
              "values['learning.samples'] = 3\n"
              "d = row['speed_mps']\n"
              "e = PARAMETERS_BY_NAME['learning.samples']\n")
    assert [line for line, _ in raw_parameter_reads(source, names)] == [1, 2, 3]


#: Modules allowed past :data:`MAX_MODULE_LINES`, each with its reason (none now).
LONG_MODULES_ALLOWED: Dict[str, str] = {}
#: A module longer than this has seams to split along.
MAX_MODULE_LINES = 500


def test_no_module_is_longer_than_500_lines_without_a_reason():
    root = PACKAGE.parent
    long = {str(path.relative_to(root)): lines
            for folder in (PACKAGE, root / 'test', root / 'evaluation', root / 'benchmarks',
                           root / 'tools')
            for path in folder.rglob('*.py')
            if (lines := len(path.read_text(encoding='utf-8').splitlines()))
            > MAX_MODULE_LINES}
    assert set(long) == set(LONG_MODULES_ALLOWED), long
