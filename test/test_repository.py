"""The repository stands on its own (no tracked file points outside the workspace, the fixtures it reads are in it),
and its shell set-up behaves in a user's shell."""
import subprocess
from pathlib import Path

from conftest import WORKSPACE

# Built from parts so that this file does not itself hold what it looks for.
OUTSIDE = ('..' + '/shared', 'shared' + '/fixtures', 'shared' + '/reference', 'DESIGN' + '.md')


def _tracked_files() -> list[Path]:
    listing = subprocess.run(['git', 'ls-files', '-z'], cwd=WORKSPACE, capture_output=True, check=True).stdout
    return [WORKSPACE / name for name in listing.decode().split('\0') if name]


def test_no_tracked_file_refers_outside_the_repository():
    files = _tracked_files()
    assert len(files) > 100, 'git ls-files listed almost nothing: not the workspace checkout?'
    offenders = []
    for path in files:
        if not path.is_file():
            continue
        text = path.read_bytes().decode('utf-8', errors='replace')
        offenders += [f'{path.relative_to(WORKSPACE)}: {needle}' for needle in OUTSIDE if needle in text]
    assert not offenders, 'files that refer to material outside the repository:\n' + '\n'.join(offenders)


def test_every_fixture_is_tracked_and_named_in_its_readme():
    tracked = set(_tracked_files())
    fixtures = WORKSPACE / 'test' / 'fixtures'
    for folder in (fixtures / 'ardrone', fixtures / 'aruco'):
        readme = (folder / 'README.md').read_text()
        for path in sorted(folder.rglob('*')):
            if path.is_file() and path.name != 'README.md':
                assert path in tracked, f'{path} is not tracked by git'
                named = path.name if path.parent == folder else f'{path.parent.name}/*{path.suffix}'
                assert named in readme or path.name in readme, f'{path} is not named in {folder}/README.md'


def test_env_sh_leaves_the_shell_options_as_they_were_and_may_be_sourced_twice():
    script = WORKSPACE / 'scripts' / 'env.sh'
    for options, expect in (('set +u', 'nounset off'), ('set -u', 'nounset on')):
        out = subprocess.run(['bash', '-c', f'{options}; source {script}; source {script}; '
                              '[[ $- == *u* ]] && echo nounset on || echo nounset off; '
                              'echo "ament: $AMENT_PREFIX_PATH"; echo "left: ${_landing_ws:-none}"'],
                             capture_output=True, text=True, check=True).stdout
        assert expect in out, out
        assert out.count('/.venv') == 1 and 'left: none' in out, out
