"""The generated documentation is never stale."""

from uav_power_estimator.jobs.reference import render_parameter_reference


def test_the_parameter_reference_is_generated_from_the_table(repo_root):
    path = repo_root / 'docs' / 'parameter_reference.md'
    assert path.read_text(encoding='utf-8') == render_parameter_reference(), (
        f'{path} is stale: python -m uav_power_estimator.jobs.reference {path}')


def test_the_front_page_stays_a_front_page(repo_root):
    text = (repo_root / 'README.md').read_text(encoding='utf-8')
    assert len(text) < 10_000, f'README.md is {len(text)} characters'
    for link in ('docs/models.md', 'docs/evaluation.md', 'docs/node.md', 'docs/cli.md',
                 'docs/benchmarks.md', 'docs/parameter_reference.md'):
        assert link in text and (repo_root / link).is_file(), link


def test_the_parameter_reference_lists_every_parameter():
    from uav_power_estimator.core.parameters import ALL_PARAMETERS
    rows = [line for line in render_parameter_reference().splitlines()
            if line.startswith('| `')]
    listed = [row.split('`')[1] for row in rows]
    assert sorted(listed) == sorted(spec.name for spec in ALL_PARAMETERS)
