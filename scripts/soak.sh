#!/usr/bin/env bash
# Load and soak of compute_ik: four clients, random and malformed requests, as fast as
# they go, for SECONDS (default 300). Exit 0 when every answer was right, none was lost
# and the server's RSS grew by at most 10 MB.   scripts/soak.sh [SECONDS]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh" >&2
# shellcheck disable=SC1091
. "$root/scripts/env.sh"
scara_private_domain 1 "${SCARA_BENCH_DOMAIN_ID:-}"
exec python -m scara_testing.soak "$@"
