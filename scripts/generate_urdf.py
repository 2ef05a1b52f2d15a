"""Write config/scara.urdf from config/scara.yaml (or check it: --check).

    python scripts/generate_urdf.py [--params-file F] [--output F] [--check]
"""
import pathlib
import sys

from scara_description.core.description import ConfigError, load_description
from scara_description.core.urdf import urdf_text
from scara_runtime.cli import ArgumentParser

ROOT = pathlib.Path(__file__).resolve().parents[1]


def main(argv) -> int:
    parser = ArgumentParser(prog='scripts/generate_urdf.py')
    parser.add_argument('--params-file', default=str(ROOT / 'config' / 'scara.yaml'))
    parser.add_argument('--output', default=str(ROOT / 'config' / 'scara.urdf'))
    parser.add_argument('--check', action='store_true',
                        help='exit 1 when the output file differs from a fresh generation')
    args = parser.parse_args(argv)
    try:
        text = urdf_text(load_description(args.params_file))
    except ConfigError as error:
        print(f'generate_urdf: {error}', file=sys.stderr)
        return 2
    output = pathlib.Path(args.output)
    if args.check:
        if not output.exists() or output.read_text() != text:
            print(f'{output} is stale: run python scripts/generate_urdf.py', file=sys.stderr)
            return 1
        return 0
    output.write_text(text)
    print(f'written: {output}')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
