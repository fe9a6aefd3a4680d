#!/usr/bin/env bash
# Fails when a C++ file in the repository is not formatted as .clang-format says.
# Fix with: clang-format -i <files>
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
command -v clang-format >/dev/null || { echo "check-format.sh: clang-format is missing; run scripts/setup.sh --deps-only" >&2; exit 1; }
mapfile -t files < <(git ls-files '*.cpp' '*.h')
bad=()
for f in "${files[@]}"; do
  clang-format --dry-run -Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if [ ${#bad[@]} -gt 0 ]; then
  echo "check-format.sh: ${#bad[@]} file(s) are not formatted; run: clang-format -i ${bad[*]}" >&2
  exit 1
fi
echo "check-format.sh: ${#files[@]} files formatted as .clang-format says"
