#!/usr/bin/env bash
# Installs the Debian packages victor's build, tests and demo need, where they are missing.
set -euo pipefail
packages=(cmake ninja-build g++ git libeigen3-dev catch2 libstb-dev nlohmann-json3-dev libbenchmark-dev
          zlib1g-dev libutf8proc-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "victor: installing Debian packages: ${missing[*]}" >&2
  sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi
