#!/usr/bin/env bash
# Every C++ source follows the committed .clang-format (the check CI runs; fix with
#   git ls-files '*.cpp' '*.hpp' '*.inc' | xargs clang-format -i).
set -euo pipefail
root=$1
cd "$root"
mapfile -t files < <(find src include tests bench -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.inc' \) | sort)
if clang-format --dry-run --Werror "${files[@]}"; then
  echo "clang-format: ${#files[@]} files clean"
else
  echo "clang-format: the files above differ from .clang-format" >&2
  exit 1
fi
