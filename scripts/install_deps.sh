#!/usr/bin/env bash
# Installs what valvetrain_hil needs on Debian 12 and says what it does: the apt packages in
# scripts/apt-packages.txt that are missing, and the pinned PyPI test tools into .venv.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
mapfile -t wanted < <(grep -v -e '^#' -e '^[[:space:]]*$' "$here/scripts/apt-packages.txt")
missing=()
for p in "${wanted[@]}"; do
  if dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    :
  else
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "deps: all ${#wanted[@]} Debian packages already installed"
else
  echo "deps: installing ${#missing[@]} missing Debian package(s): ${missing[*]}"
  echo "deps: already installed, skipped: $(( ${#wanted[@]} - ${#missing[@]} ))"
  sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "deps: not root and no sudo: install them by hand" >&2; exit 1; }
    sudo_cmd=(sudo)
  fi
  "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

venv="$here/.venv"
stamp="$venv/.requirements-test.txt"
if [ -x "$venv/bin/python" ] && cmp -s "$here/scripts/requirements-test.txt" "$stamp"; then
  echo "deps: .venv up to date ($(grep -v '^#' "$here/scripts/requirements-test.txt" | tr '\n' ' '))"
else
  echo "deps: creating .venv (system site packages visible) with the pinned PyPI test tools"
  /usr/bin/python3 -m venv --system-site-packages "$venv"
  "$venv/bin/pip" install -q --disable-pip-version-check -r "$here/scripts/requirements-test.txt"
  cp "$here/scripts/requirements-test.txt" "$stamp"
fi
