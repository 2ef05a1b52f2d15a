"""Docs that stay true: every option of the scripts people type is on the command-line page,
in its script's section; every argument of the launch file too; the README stays short and
its links, and the docs', lead to files that exist."""
import re
import subprocess

import pytest
from conftest import ROOT

PAGE = ROOT / 'docs' / 'command-line.md'
OPTION = re.compile(r'(?<![\w-])(--[a-z][a-z0-9-]*)')


def section(title: str) -> str:
    """The text of the command-line page's section ``## title``, up to the next one."""
    text = PAGE.read_text()
    start = text.index(f'\n## {title}\n')
    end = text.find('\n## ', start + 1)
    return text[start:end if end > 0 else None]


def help_text(script: str, *words: str) -> str:
    result = subprocess.run([str(ROOT / 'scripts' / script), *words, '--help'],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    return result.stdout


def options(text: str) -> set[str]:
    return set(OPTION.findall(text)) - {'--help'}


@pytest.mark.parametrize('script', ['launch.sh', 'record.sh', 'play.sh', 'status.sh'])
def test_every_option_of_a_script_is_on_the_command_line_page(script):
    found = options(help_text(script))
    assert found, f'{script} --help names no option'
    documented = section(f'scripts/{script}')
    missing = sorted(o for o in found if f'`{o}' not in documented)
    assert not missing, f'{script}: {missing} not in docs/command-line.md'


def test_every_command_and_option_of_call_sh_is_on_the_page():
    documented = section('scripts/call.sh')
    usage = help_text('call.sh')
    commands = re.search(r'\{([a-z,-]+)\}', usage)[1].split(',')
    assert {'fk', 'ik', 'jacobian', 'trajectory', 'player', 'lifecycle'} <= set(commands)
    missing = [c for c in commands if f'`{c}' not in documented]
    for command in commands:
        missing += [f'{command} {o}' for o in sorted(options(help_text('call.sh', command)))
                    if f'`{o}' not in documented]
    missing += [o for o in sorted(options(usage)) if f'`{o}' not in documented]
    assert not missing, f'call.sh: {missing} not in docs/command-line.md'


def test_every_launch_file_argument_is_on_the_page():
    source = (ROOT / 'ros2_ws/src/scara_bringup/launch/scara.launch.py').read_text()
    arguments = re.findall(r"DeclareLaunchArgument\('(\w+)'", source)
    assert len(arguments) >= 10
    documented = section('launch/scara.launch.py (full installs)')
    missing = [a for a in arguments if f'| `{a}` |' not in documented]
    assert not missing, f'scara.launch.py: {missing} not in docs/command-line.md'


def test_the_readme_is_short_and_its_links_lead_somewhere():
    readme = ROOT / 'README.md'
    assert len(readme.read_text().splitlines()) <= 250
    broken = []
    for page in [readme, *sorted((ROOT / 'docs').glob('*.md'))]:
        for target in re.findall(r'\]\(([^)#\s]+)(?:#[^)]*)?\)', page.read_text()):
            if '://' in target:
                continue
            if not (page.parent / target).exists():
                broken.append(f'{page.relative_to(ROOT)} -> {target}')
    assert not broken, broken


def test_every_docs_page_is_in_the_readme_index():
    readme = (ROOT / 'README.md').read_text()
    missing = [p.name for p in sorted((ROOT / 'docs').glob('*.md'))
               if f'(docs/{p.name})' not in readme]
    assert not missing, f'not linked from the README: {missing}'
