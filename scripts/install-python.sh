#!/usr/bin/env bash
# Installs the Python module a build made (build/PRESET/python/rassl*.so) for
# Debian's python3, into its site folder for locally installed modules
# (/usr/local/lib/python3.X/dist-packages), so that `import rassl` works
# from /usr/bin/python3 anywhere.
#   scripts/install-python.sh [PRESET]   (default: release)
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-release}"
module="$(ls build/"$preset"/python/rassl*.so 2>/dev/null | head -1 || true)"
if [ -z "$module" ]; then
  echo "rassl: no Python module in build/$preset/python (built with RASSL_PYTHON=ON?)" >&2
  exit 1
fi
site="$(/usr/bin/python3 -c 'import site; print(site.getsitepackages()[0])')"
sudo_cmd=""
[ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
$sudo_cmd mkdir -p "$site"
$sudo_cmd install -m 0644 "$module" "$site/"
echo "rassl: installed $(basename "$module") into $site"
