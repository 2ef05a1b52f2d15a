#!/usr/bin/env bash
# Identify the arm's inertial and friction parameters from a recorded bag (see scripts/identify.py).
#   scripts/identify.sh BAG [--out FILE] [--validate BAG2] [--plot PNG] [--prior YAML]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh" >&2
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
exec python "$root/scripts/identify.py" "$@"
