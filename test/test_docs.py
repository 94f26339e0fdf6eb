"""The documentation against the workspace it describes: every link resolves, every command it shows (in a bash
block, or inline starting with one of the workspace's executables) names an executable that is installed, with
options that executable's --help lists, and the workspace files it names exist. What the commands do is tested
where each is exercised (test_bag_replay runs land --record, evaluate and land --replay; test_landing_e2e run.sh's
land; the packages' own tests the nodes, detect_folder, record and play)."""
import re
import shlex
import subprocess
from functools import cache
from pathlib import Path

import pytest
from conftest import WORKSPACE, installed

DOCS = [WORKSPACE / 'README.md', *sorted((WORKSPACE / 'docs').glob('*.md'))]
SCRIPTS = {'./run.sh': 'land', './test.sh': None}  # the two commands: run.sh passes its arguments to land
WORKSPACE_PATHS = ('config/', 'scripts/', 'install/', 'docs/', 'test/', 'src/')


def _installed() -> dict[str, Path]:
    """Every executable the packages install, by name."""
    return {p.name: p for p in WORKSPACE.glob('install/*/lib/*/*') if p.is_file() and p.stat().st_mode & 0o111}


def _blocks(text: str) -> list[str]:
    return [m.group(1) for m in re.finditer(r'```(?:bash|sh)\n(.*?)```', text, re.S)]


def _block_commands(block: str) -> list[str]:
    """The command lines of a bash block, continuations joined, comments dropped, VAR=value expanded."""
    variables, lines = {}, []
    for line in block.replace('\\\n', ' ').splitlines():
        line = re.split(r'\s+#\s', line, maxsplit=1)[0].strip()
        if not line or line.startswith('#'):
            continue
        assignment = re.fullmatch(r'([A-Z_]+)=(\S+)', line)
        if assignment:
            variables[assignment.group(1)] = assignment.group(2)
            continue
        lines.append(re.sub(r'\$([A-Z_]+)', lambda m: variables.get(m.group(1), m.group(0)), line))
    return lines


def _inline_commands(text: str, names: set[str]) -> list[str]:
    """Inline code that starts with an installed executable (by path or name) and passes it options."""
    prose = re.sub(r'```.*?```', '', text, flags=re.S).replace('\n', ' ')
    spans = [s.strip() for s in re.findall(r'`([^`]+)`', prose)]
    return [s for s in spans if re.search(r'\s\[?-', s) and (s.split()[0] in names or s.startswith('install/'))]


def _commands() -> list[tuple[str, str]]:
    names = set(_installed())
    found = []
    for path in DOCS:
        text = path.read_text()
        for command in [c for b in _blocks(text) for c in _block_commands(b)] + _inline_commands(text, names):
            found.append((path.relative_to(WORKSPACE).as_posix(), command))
    return found


@cache
def _help(executable: Path) -> str:
    done = subprocess.run([str(executable), '--help'], capture_output=True, text=True, timeout=120, cwd=WORKSPACE)
    assert done.returncode == 0, f'{executable} --help: {done.stderr[-500:]}'
    return done.stdout


def _executable(words: list[str]) -> tuple[Path | None, list[str]]:
    """The installed executable a command runs, and the arguments it gets; None for a shell built-in or the suite."""
    installed = _installed()
    first = words[0]
    if first in SCRIPTS:
        assert (WORKSPACE / first).exists(), first
        return (installed[SCRIPTS[first]] if SCRIPTS[first] else None), words[1:]
    if first in ('source', 'export', 'cp'):
        return None, []
    if words[:2] == ['ros2', 'run']:
        package, name = words[2:4]
        path = WORKSPACE / 'install' / package / 'lib' / package / name
        assert path.exists(), f'ros2 run {package} {name}: no such executable installed'
        return path, words[4:]
    if words[:2] == ['ros2', 'service']:
        return None, []
    path = WORKSPACE / first if '/' in first else installed.get(first)
    assert path is not None and path.exists(), f'{first}: not an executable of this workspace'
    return path, words[1:]


@pytest.mark.parametrize('where, command', [pytest.param(w, c, id=f'{w}: {c[:60]}') for w, c in _commands()])
def test_each_command_in_the_docs_runs_an_installed_executable_with_options_it_takes(where, command):
    words = shlex.split(command.replace('[', ' ').replace(']', ' ').replace('|', ' '))
    executable, arguments = _executable(words)
    named = [w.split(':=')[-1] for w in words if w.startswith(WORKSPACE_PATHS) or ':=' in w]
    for name in named:
        if name.startswith(WORKSPACE_PATHS):
            assert list(WORKSPACE.glob(name)), f'{where}: `{command}` names {name}, which does not exist'
    if executable is None:
        return
    options = [a.split('=')[0] for a in (arguments[:arguments.index('--ros-args')] if '--ros-args' in arguments
                                         else arguments) if a.startswith('--')]
    if options:
        listed = _help(executable)
        unknown = [o for o in options if not re.search(re.escape(o) + r'\b', listed)]
        assert not unknown, f'{where}: `{command}`: {executable.name} takes no {", ".join(unknown)}'


def test_every_link_in_the_docs_resolves():
    broken = []
    for path in DOCS:
        for target in re.findall(r'\]\(([^)#\s]+)(?:#[^)]*)?\)', path.read_text()):
            if not re.match(r'[a-z]+://', target) and not (path.parent / target).exists():
                broken.append(f'{path.relative_to(WORKSPACE)}: {target}')
    assert not broken, broken


def test_the_docs_show_commands():
    """The parametrised test above has something to check: the README's two commands and the docs' own."""
    commands = _commands()
    assert ('README.md', './run.sh') in commands and ('README.md', './test.sh') in commands
    assert len(commands) > 30


def test_the_tables_of_the_docs_are_what_their_sources_give():
    """The benchmarks' tables are their JSON's, the parameter tables the nodes' declarations (docs_tables)."""
    pages = [str(WORKSPACE / 'docs' / name) for name in ('results.md', 'nodes.md')]
    done = subprocess.run([installed('landing_bench', 'docs_tables'), *pages, '--check'], capture_output=True,
                          text=True, timeout=120, cwd=WORKSPACE)
    assert done.returncode == 0, done.stderr
    assert (WORKSPACE / 'docs' / 'nodes.md').read_text().count('<!-- parameters ') == 5
