#!/usr/bin/env bash
# Workspace, manipulability and condition-number maps (see scripts/workspace.py).
#   scripts/workspace.sh OUTDIR [--configurations N] [--bins B] [--seed S] [--params-file YAML]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh" >&2
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
exec python "$root/scripts/workspace.py" "$@"
