"""Write docs/parameters.md and the commented node defaults of config/scara.yaml from the
nodes' parameter schemas (or check them: --check, exit 1 naming what is stale).

    python scripts/generate_parameters.py [--check]
"""
import pathlib
import sys

from scara_bringup.parameter_reference import commented_defaults, markdown
from scara_description.core.description import ConfigError, load_description
from scara_runtime.cli import ArgumentParser

ROOT = pathlib.Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config' / 'scara.yaml'
PAGE = ROOT / 'docs' / 'parameters.md'
#: config/scara.yaml from this line on is written here
MARKER = '# Node-specific settings, with their defaults'
HEADER = [
    MARKER + ' (written from the nodes\' schemas by',
    '# scripts/generate_parameters.py: do not edit below; docs/parameters.md says more).',
    '# They are commented out on purpose: a node-specific block here would take precedence',
    '# over `-p name:=value` on the command line (rcl prefers the more specific node name),',
    '# so uncomment only what you change.',
]


def outputs() -> dict[pathlib.Path, str]:
    """Each file and the text it should hold."""
    robot = load_description(CONFIG)
    config = CONFIG.read_text()
    head = config[:config.index(MARKER)] if MARKER in config else config.rstrip('\n') + '\n\n'
    return {PAGE: '\n'.join(markdown(robot)) + '\n',
            CONFIG.resolve(): head + '\n'.join(HEADER + commented_defaults(robot)) + '\n'}


def main(argv) -> int:
    parser = ArgumentParser(prog='scripts/generate_parameters.py')
    parser.add_argument('--check', action='store_true',
                        help='exit 1 when a file differs from a fresh generation')
    args = parser.parse_args(argv)
    try:
        wanted = outputs()
    except ConfigError as error:
        print(f'generate_parameters: {error}', file=sys.stderr)
        return 2
    stale = [path for path, text in wanted.items()
             if not path.exists() or path.read_text() != text]
    if args.check:
        for path in stale:
            print(f'{path.relative_to(ROOT)} is stale: run python scripts/generate_parameters.py',
                  file=sys.stderr)
        return 1 if stale else 0
    for path in stale:
        path.write_text(wanted[path])
        print(f'written: {path.relative_to(ROOT)}')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
